//! `dyngen analyze` and `dyngen simulate`: a trajectory through the analyses, written as a
//! summary table on stdout, a CSV of every time series and SVG plots in the output folder.

use super::plot::{Series, chart};
use super::{Failure, write_out};
use crate::analysis::ctc::{self, Gains};
use crate::analysis::{self, Check, Peak, RuntimeDynamics};
use crate::model::Robot;
use crate::trajectory::Trajectory;
use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Runs with more samples than this print a progress line every tenth.
const PROGRESS_FROM: usize = 200_000;

/// Plots keep about this many points per series.
const PLOT_POINTS: usize = 4000;

pub type Inputs = super::Inputs<Robot>;

pub(super) fn create(path: &Path) -> Result<BufWriter<std::fs::File>, Failure> {
    std::fs::File::create(path)
        .map(BufWriter::new)
        .map_err(|e| Failure::invalid(format!("{}: error: cannot write: {e}", path.display())))
}

pub(super) fn io_error(path: &Path) -> impl Fn(std::io::Error) -> Failure + '_ {
    move |e| Failure::invalid(format!("{}: error: cannot write: {e}", path.display()))
}

/// A progress line on stderr at every tenth of a long run.
pub(super) struct Progress {
    total: usize,
    next: usize,
    what: &'static str,
}

impl Progress {
    pub(super) fn new(total: usize, what: &'static str) -> Self {
        Progress {
            total,
            next: total / 10,
            what,
        }
    }

    pub(super) fn tick(&mut self, done: usize) {
        if self.total > PROGRESS_FROM && done >= self.next {
            eprintln!(
                "{}: {}% ({done} of {})",
                self.what,
                100 * done / self.total,
                self.total
            );
            self.next += self.total / 10;
        }
    }
}

/// Per-joint plot series, thinned to about [`PLOT_POINTS`].
pub(super) struct Plots {
    stride: usize,
    series: Vec<Vec<Vec<(f64, f64)>>>,
}

impl Plots {
    pub(super) fn new(kinds: usize, dof: usize, samples: usize) -> Self {
        Plots {
            stride: samples.div_ceil(PLOT_POINTS).max(1),
            series: vec![vec![Vec::new(); dof]; kinds],
        }
    }

    pub(super) fn push(&mut self, k: usize, t: f64, values: &[&[f64]]) {
        if k.is_multiple_of(self.stride) {
            for (kind, v) in values.iter().enumerate() {
                for (i, &x) in v.iter().enumerate() {
                    self.series[kind][i].push((t, x));
                }
            }
        }
    }

    pub(super) fn draw(
        &self,
        kind: usize,
        path: &Path,
        title: &str,
        unit: &str,
        names: &[&str],
    ) -> Result<(), Failure> {
        let series: Vec<Series<'_>> = names
            .iter()
            .zip(&self.series[kind])
            .map(|(label, points)| Series { label, points })
            .collect();
        chart(path, title, unit, &series).map_err(Failure::invalid)
    }
}

pub fn analyze(inputs: &Inputs, out: &mut dyn Write) -> Result<(), Failure> {
    let Inputs {
        system: robot,
        trajectory,
        out_dir,
    } = inputs;
    let names = robot.joint_names();
    let csv_path = out_dir.join("analysis.csv");
    let mut csv = create(&csv_path)?;
    let mut header = String::from("t");
    for n in &names {
        for col in ["q", "qd", "qdd", "tau", "power"] {
            write!(header, ",{col}[{}]", csv_field(n)).expect("writing to a String");
        }
    }
    writeln!(csv, "{header}").map_err(io_error(&csv_path))?;
    let dynamics = RuntimeDynamics::new(robot);
    let samples = trajectory.samples();
    let mut plots = Plots::new(3, robot.dof(), samples);
    let mut progress = Progress::new(samples, "analyze");
    let mut k = 0;
    let mut write_error = None;
    let mut line = String::new();
    let report = analysis::analyze(robot, &dynamics, trajectory, |s| {
        let power: Vec<f64> = s.tau.iter().zip(s.qd).map(|(t, v)| t * v).collect();
        line.clear();
        write!(line, "{}", s.t).expect("writing to a String");
        for (i, p) in power.iter().enumerate() {
            write!(
                line,
                ",{},{},{},{},{p}",
                s.q[i], s.qd[i], s.qdd[i], s.tau[i]
            )
            .expect("writing to a String");
        }
        if let Err(e) = writeln!(csv, "{line}") {
            write_error.get_or_insert(e);
        }
        plots.push(k, s.t, &[s.tau, s.qd, &power]);
        k += 1;
        progress.tick(k);
    });
    if let Some(e) = write_error {
        return Err(io_error(&csv_path)(e));
    }
    csv.flush().map_err(io_error(&csv_path))?;
    let plot_files = [
        ("torque.svg", "Joint torques and forces", "N m | N"),
        ("velocity.svg", "Joint velocities", "rad/s | m/s"),
        ("power.svg", "Joint power tau qd", "W"),
    ];
    for (kind, (file, title, unit)) in plot_files.iter().enumerate() {
        plots.draw(
            kind,
            &out_dir.join(file),
            &format!("{} — {title}", robot.name),
            unit,
            &names,
        )?;
    }
    let mut text = summary(robot, trajectory, &report);
    writeln!(
        text,
        "\nwrote {} and {}",
        csv_path.display(),
        plot_files
            .iter()
            .map(|(f, ..)| out_dir.join(f).display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
    .expect("writing to a String");
    write_out(out, text.trim_end())
}

/// A joint name inside a CSV header: no commas, quotes or line breaks.
pub(super) fn csv_field(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c == ',' || c == '"' || c.is_control() {
                '_'
            } else {
                c
            }
        })
        .collect()
}

fn check_text(c: Check) -> String {
    match c {
        Check::NoLimit => "no limit".into(),
        Check::Pass { limit } => format!("ok (<= {limit})"),
        Check::Fail { limit } => format!("FAIL (> {limit})"),
    }
}

fn peak_text(p: &Peak) -> String {
    format!("{:>10.4} @ {:.3} s", p.value, p.time)
}

fn summary(robot: &Robot, trajectory: &Trajectory, report: &analysis::Report) -> String {
    let mut s = format!(
        "robot `{}`: {} samples over {} s at {} Hz\n\n{:<12} {:>24} {:>10} {:>24} {:>24} {:>11}  {:<18} {:<18}\n",
        robot.name,
        report.samples,
        trajectory.duration,
        trajectory.sample_rate,
        "joint",
        "peak torque/force",
        "rms",
        "peak speed",
        "peak power (W)",
        "energy (J)",
        "effort limit",
        "velocity limit",
    );
    for j in &report.joints {
        writeln!(
            s,
            "{:<12} {:>24} {:>10.4} {:>24} {:>24} {:>11.4}  {:<18} {:<18}",
            j.name,
            peak_text(&j.peak_torque),
            j.rms_torque,
            peak_text(&j.peak_speed),
            peak_text(&j.peak_power),
            j.energy,
            check_text(j.effort),
            check_text(j.velocity),
        )
        .expect("writing to a String");
    }
    let motors: Vec<_> = report
        .joints
        .iter()
        .filter_map(|j| j.electrical.as_ref().map(|e| (j, e)))
        .collect();
    if !motors.is_empty() {
        writeln!(
            s,
            "\n{:<12} {:>24} {:>24} {:>12} {:>12}",
            "DC motor", "peak current (A)", "peak voltage (V)", "drawn (J)", "copper (J)"
        )
        .expect("writing to a String");
        for (j, e) in motors {
            writeln!(
                s,
                "{:<12} {:>24} {:>24} {:>12.4} {:>12.4}",
                j.name,
                peak_text(&e.peak_current),
                peak_text(&e.peak_voltage),
                e.energy,
                e.copper_loss
            )
            .expect("writing to a String");
        }
    }
    writeln!(
        s,
        "\nmechanical energy E = integral of sum |tau_i qd_i| dt = {:.6} J; peak total power {:.4} W",
        report.energy, report.peak_power
    )
    .expect("writing to a String");
    let unlimited = report
        .joints
        .iter()
        .filter(|j| j.effort == Check::NoLimit || j.velocity == Check::NoLimit)
        .count();
    let verdict = match (report.passed(), unlimited) {
        (false, _) => "some joint exceeds its effort or velocity limit (FAIL above)".to_owned(),
        (true, 0) => "every joint within its effort and velocity limits".to_owned(),
        (true, k) => format!(
            "no limit exceeded; {k} of {} joints lack an effort or velocity limit in the description",
            report.joints.len()
        ),
    };
    writeln!(s, "{verdict}").expect("writing to a String");
    s
}

/// What `dyngen simulate` was asked for.
pub struct SimulateOptions {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    pub dt: f64,
    /// Relative error of the controller's masses and inertias.
    pub mismatch: f64,
    /// The controller's model leaves the joint friction out.
    pub unmodelled_friction: bool,
    /// Initial position error per joint.
    pub offset: Vec<f64>,
}

pub fn simulate(inputs: &Inputs, o: &SimulateOptions, out: &mut dyn Write) -> Result<(), Failure> {
    let Inputs {
        system: robot,
        trajectory,
        out_dir,
    } = inputs;
    let n = robot.dof();
    let names = robot.joint_names();
    let plant = RuntimeDynamics::new(robot);
    let model = RuntimeDynamics::new(&ctc::controller_model(
        robot,
        o.mismatch,
        o.unmodelled_friction,
    ));
    let csv_path = out_dir.join("simulation.csv");
    let mut csv = create(&csv_path)?;
    let mut header = String::from("t");
    for name in &names {
        for col in ["q", "q_desired", "error", "tau"] {
            write!(header, ",{col}[{}]", csv_field(name)).expect("writing to a String");
        }
    }
    writeln!(csv, "{header}").map_err(io_error(&csv_path))?;
    let steps = (trajectory.duration / o.dt).round() as usize;
    let mut plots = Plots::new(2, n, steps + 1);
    let mut progress = Progress::new(steps + 1, "simulate");
    let (mut k, mut write_error, mut line) = (0, None, String::new());
    let gains = Gains {
        kp: o.kp.clone(),
        kd: o.kd.clone(),
    };
    let tracking = ctc::simulate(&plant, &model, trajectory, &gains, o.dt, &o.offset, |s| {
        line.clear();
        write!(line, "{}", s.t).expect("writing to a String");
        for i in 0..s.q.len() {
            write!(
                line,
                ",{},{},{},{}",
                s.q[i], s.q_desired[i], s.error[i], s.tau[i]
            )
            .expect("writing to a String");
        }
        if let Err(e) = writeln!(csv, "{line}") {
            write_error.get_or_insert(e);
        }
        plots.push(k, s.t, &[s.error, s.tau]);
        k += 1;
        progress.tick(k);
    });
    if let Some(e) = write_error {
        return Err(io_error(&csv_path)(e));
    }
    csv.flush().map_err(io_error(&csv_path))?;
    let title = format!("{} — computed-torque tracking error", robot.name);
    plots.draw(
        0,
        &out_dir.join("tracking_error.svg"),
        &title,
        "rad | m",
        &names,
    )?;
    let title = format!("{} — computed-torque joint torques", robot.name);
    plots.draw(1, &out_dir.join("torque.svg"), &title, "N m | N", &names)?;
    let mut s = format!(
        "robot `{}`: computed-torque control, {} RK4 steps of {} s, mismatch {}, friction {}\n\n{:<12} {:>8} {:>8} {:>14} {:>14} {:>14} {:>14}\n",
        robot.name,
        tracking.steps,
        o.dt,
        o.mismatch,
        if o.unmodelled_friction {
            "unmodelled"
        } else {
            "modelled"
        },
        "joint",
        "K_P",
        "K_D",
        "max |e|",
        "rms e",
        "final e",
        "peak |tau|"
    );
    for (i, name) in names.iter().enumerate() {
        writeln!(
            s,
            "{:<12} {:>8} {:>8} {:>14.6e} {:>14.6e} {:>14.6e} {:>14.4}",
            name,
            o.kp[i],
            o.kd[i],
            tracking.max_error[i],
            tracking.rms_error[i],
            tracking.final_error[i],
            tracking.peak_torque[i]
        )
        .expect("writing to a String");
    }
    if !tracking.finite {
        writeln!(
            s,
            "\nthe simulation diverged (state no longer finite); try a smaller --dt or other gains"
        )
        .expect("writing to a String");
    }
    writeln!(
        s,
        "\nwrote {}, {} and {}",
        csv_path.display(),
        out_dir.join("tracking_error.svg").display(),
        out_dir.join("torque.svg").display()
    )
    .expect("writing to a String");
    write_out(out, s.trim_end())?;
    if tracking.finite {
        Ok(())
    } else {
        Err(Failure::invalid("error: the simulation diverged"))
    }
}
