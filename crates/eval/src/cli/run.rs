//! `drift-eval run`: one filter over one take, written as `t_s,qw,qx,qy,qz`.

use super::engine;
use super::error::CliResult;
use super::input;
use super::names;
use clap::Args;
use drift_core::EarthFrame;
use imu_io::cli::FilterArgs;
use imu_io::spec::RunSpec;
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The take: take CSV (`.csv`, `.csv.gz`) or MCAP log (`.mcap`).
    pub take: PathBuf,
    /// Sensor location in an MCAP log (default: the first sensor).
    #[arg(long)]
    pub sensor: Option<String>,
    /// Filter configuration.
    #[command(flatten)]
    pub filter: FilterArgs,
    /// Earth frame of the written orientation: enu, ned.
    #[arg(long, value_parser = names::parse_frame, default_value = "enu")]
    pub frame: EarthFrame,
    /// Output CSV: `t_s,qw,qx,qy,qz`, one row per input row.
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Serialize)]
struct RunReport {
    take: PathBuf,
    output: PathBuf,
    rows: usize,
    frame: &'static str,
    config: RunSpec,
    label: String,
    updates: u32,
    skipped: u32,
    gyro_only: u32,
    mag_degraded: u32,
    category: Option<&'static str>,
    rest_phases: u32,
    /// The adaptive filter's saturation stage: what clipped (absent for other filters).
    #[serde(skip_serializing_if = "Option::is_none")]
    clipping: Option<Clipping>,
}

/// Clipping found by the adaptive filter's saturation stage (issue 11, docs/sport.md).
#[derive(Serialize)]
struct Clipping {
    /// Gyroscope samples with a clipped axis, and their runs.
    gyro_samples: u32,
    gyro_intervals: u32,
    /// Accelerometer samples with a clipped axis, and their runs.
    acc_samples: u32,
    acc_intervals: u32,
    /// Times the bridge check took the other rate (bridged or measured) after a clip.
    bridge_switches: u32,
}

impl Clipping {
    fn line(&self) -> String {
        format!(
            "clipping: gyroscope {} samples in {} intervals, accelerometer {} samples in {} intervals; \
             bridge-check switches: {}",
            self.gyro_samples, self.gyro_intervals, self.acc_samples, self.acc_intervals, self.bridge_switches
        )
    }
}

/// Runs the command.
pub fn main(a: RunArgs, json: bool) -> CliResult<()> {
    let spec = a.filter.spec()?;
    let take = input::read_sensor(&a.take, a.sensor.as_deref())?;
    let est = engine::estimate(&spec, &take, &a.take)?;
    let frame = a.frame;
    let q: Vec<[f64; 4]> = est
        .q
        .iter()
        .map(|q| match drift_eval::quat::to_unit(q) {
            Some(u) => engine::arr(&frame.from_enu(u)),
            None => *q,
        })
        .collect();
    super::quats::write_quats(&a.output, &take.t_s, &q)?;
    let d = est.diagnostics.filter;
    let rep = RunReport {
        take: a.take.clone(),
        output: a.output.clone(),
        rows: q.len(),
        frame: names::frame_name(a.frame),
        label: spec.label(),
        config: spec.clone(),
        updates: d.updates,
        skipped: d.skipped,
        gyro_only: d.gyro_only,
        mag_degraded: d.mag_degraded,
        category: est.category().map(|c| c.name()),
        rest_phases: est.rest_phases(),
        clipping: est.diagnostics.saturation.map(|s| Clipping {
            gyro_samples: s.gyro.samples,
            gyro_intervals: s.gyro.intervals,
            acc_samples: s.acc.samples,
            acc_intervals: s.acc.intervals,
            bridge_switches: est.diagnostics.bridge_switches,
        }),
    };
    if json {
        super::print_json(&rep)?;
    } else {
        println!(
            "{}: {} rows with {} → {} ({} frame; {} updates, {} skipped, {} gyro-only, {} without magnetometer)",
            a.take.display(),
            rep.rows,
            rep.label,
            a.output.display(),
            names::frame_name(a.frame).to_ascii_uppercase(),
            d.updates,
            d.skipped,
            d.gyro_only,
            d.mag_degraded
        );
        if let Some(c) = est.category() {
            println!("compensation: category {c} at the end, {} rest phases found", est.rest_phases());
        }
        if let Some(c) = rep.clipping.as_ref().filter(|c| c.gyro_samples > 0 || c.acc_samples > 0) {
            println!("{}", c.line());
        }
    }
    let mode = spec.compensation.trim().to_ascii_lowercase();
    if ["auto", "rest", "online"].contains(&mode.as_str()) && est.rest_phases() == 0 {
        super::warn(format!(
            "{}: no rest phase found (no static start?): `{mode}` ran without a measured gyro offset",
            a.take.display(),
        ));
    }
    if d.skipped > 0 {
        super::warn(format!("{} samples skipped (non-finite or zero data, or awaiting a start)", d.skipped));
    }
    Ok(())
}
