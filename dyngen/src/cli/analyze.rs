//! `dyngen analyze` and `dyngen simulate` on a robot or a parallel mechanism: a trajectory
//! through the analyses, written as a summary table on stdout, a CSV of every time series and
//! SVG plots in the output folder. A robot's joints are both its coordinates and its
//! actuators; a mechanism moves its platform coordinates with the actuators of its legs.

use super::plot::{Series, chart};
use super::units::{self, Motion};
use super::{Failure, Inputs, write_out};
use crate::analysis::ctc::{self, Gains};
use crate::analysis::{
    self, Check, Dynamics, Instant, JointLoads, Peak, Report, RuntimeDynamics, Structure,
};
use crate::parallel::PoseError;
use crate::parallel::analysis::{self as pa, Stopped};
use crate::parallel::runtime::Runtime;
use crate::system::System;
use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Runs with more samples than this print a progress line every tenth.
const PROGRESS_FROM: usize = 200_000;

/// Plots keep about this many points per series.
const PLOT_POINTS: usize = 4000;

/// What `dyngen simulate` was asked for.
pub struct SimulateOptions {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    pub dt: f64,
    /// Relative error of the controller's masses and inertias.
    pub mismatch: f64,
    /// The controller's model leaves the joint friction out.
    pub unmodelled_friction: bool,
    /// Initial position error per coordinate.
    pub offset: Vec<f64>,
}

/// The names a study's tables, CSV columns and plots use for one kind of system.
struct Words {
    kind: &'static str,
    /// Symbol of an actuator's effort in the tables, and of its rate in the CSV (a robot's
    /// rate is `qd`).
    effort: &'static str,
    rate: Option<&'static str>,
    /// Header of the per-actuator and per-coordinate tables.
    actuator: &'static str,
    coordinate_title: &'static str,
    /// The CSV's symbols of a coordinate, its rate, acceleration and desired value (`q`,
    /// `qd`, `qdd`, `q_desired`).
    columns: [&'static str; 4],
    /// The effort plots' files: of torques, of forces.
    effort_plots: [&'static str; 2],
    /// The power sum as a formula.
    power: &'static str,
}

impl Words {
    fn of(system: &System) -> Words {
        match system {
            System::Robot(_) => Words {
                kind: "robot",
                effort: "tau",
                rate: None,
                actuator: "joint",
                coordinate_title: "joint",
                columns: ["q", "qd", "qdd", "q_desired"],
                effort_plots: ["torque.svg", "force.svg"],
                power: "|tau_i qd_i|",
            },
            System::Mechanism(_) => Words {
                kind: "mechanism",
                effort: "f",
                rate: Some("rate"),
                actuator: "actuator",
                coordinate_title: "coordinate",
                columns: ["pose", "pose_rate", "pose_acceleration", "pose_desired"],
                effort_plots: ["actuator_torques.svg", "actuator_forces.svg"],
                power: "|f_a q_a'|",
            },
        }
    }
}

/// The system's dynamics and how generalised forces become actuator efforts.
enum Plant {
    Robot(Box<RuntimeDynamics>),
    Mechanism(Box<Runtime>),
}

impl Plant {
    fn new(system: &System) -> Plant {
        match system {
            System::Robot(r) => Plant::Robot(Box::new(RuntimeDynamics::new(r))),
            System::Mechanism(m) => Plant::Mechanism(Box::new(Runtime::new(m))),
        }
    }

    fn dynamics(&self) -> &dyn Dynamics {
        match self {
            Plant::Robot(d) => d.as_ref(),
            Plant::Mechanism(rt) => rt.as_ref(),
        }
    }

    /// The actuator efforts for generalised forces `tau` at `q`: a robot's are `tau` itself,
    /// a mechanism's the least-norm `f = D tau`.
    fn efforts(&self, q: &[f64], tau: &[f64]) -> Result<Vec<f64>, PoseError> {
        match self {
            Plant::Robot(_) => Ok(tau.to_vec()),
            Plant::Mechanism(rt) => rt.actuator_forces(q, tau),
        }
    }
}

fn actuator_names(system: &System) -> Vec<String> {
    match system {
        System::Robot(r) => r.joint_names().into_iter().map(str::to_owned).collect(),
        System::Mechanism(m) => m.actuator_names(),
    }
}

/// One CSV column: its header and which entry of which of the row's fields it holds.
struct Column {
    header: String,
    field: usize,
    index: usize,
}

/// One quantity of every coordinate or actuator: its CSV symbol and unit for what the
/// coordinate or actuator moves, and the row's field that holds it.
struct Quantity {
    symbol: Symbol,
    unit: fn(Motion) -> &'static str,
    field: usize,
}

enum Symbol {
    Is(&'static str),
    /// A robot's efforts are `tau` (as `identify` reads them), a mechanism's `force` or
    /// `torque`.
    Effort,
}

impl Quantity {
    fn new(symbol: &'static str, unit: fn(Motion) -> &'static str, field: usize) -> Self {
        Quantity {
            symbol: Symbol::Is(symbol),
            unit,
            field,
        }
    }

    fn effort(field: usize) -> Self {
        Quantity {
            symbol: Symbol::Effort,
            unit: Motion::effort,
            field,
        }
    }

    /// `symbol[name] (unit)`.
    fn header(&self, system: &System, name: &str, motion: Motion) -> String {
        let symbol = match (&self.symbol, system) {
            (Symbol::Is(s), _) => s,
            (Symbol::Effort, System::Robot(_)) => "tau",
            (Symbol::Effort, System::Mechanism(_)) => motion.effort_name(),
        };
        let unit = (self.unit)(motion);
        format!("{} ({unit})", crate::identify::column_name(symbol, name))
    }
}

/// The CSV columns: `per_coordinate` quantities of each coordinate and `per_actuator`
/// quantities of each actuator, joint by joint for a robot, whose joints are both.
fn columns(system: &System, per_coordinate: &[Quantity], per_actuator: &[Quantity]) -> Vec<Column> {
    let column = |q: &Quantity, name: &str, motion: Motion, index| Column {
        header: q.header(system, name, motion),
        field: q.field,
        index,
    };
    let names = system.coordinate_names();
    let motions = units::coordinates(system);
    let coordinates = names.iter().zip(&motions).enumerate();
    match system {
        System::Robot(_) => coordinates
            .flat_map(|(i, (n, &m))| {
                (per_coordinate.iter().chain(per_actuator)).map(move |q| column(q, n, m, i))
            })
            .collect(),
        System::Mechanism(mech) => {
            let (names, motions) = (mech.actuator_names(), units::actuators(system));
            let coordinate_columns = coordinates
                .flat_map(|(i, (n, &m))| per_coordinate.iter().map(move |q| column(q, n, m, i)));
            let actuator_columns = (names.iter().zip(&motions).enumerate())
                .flat_map(|(a, (n, &m))| per_actuator.iter().map(move |q| column(q, n, m, a)));
            coordinate_columns.chain(actuator_columns).collect()
        }
    }
}

/// The analysis CSV's columns: positions, rates and accelerations, then each actuator's
/// effort, rate (a mechanism's; a robot's is `qd`) and power, and a robot's joint loads:
/// bending moment and axial force; a mechanism's platform pose (its dependent parameters
/// included) and velocity.
fn analysis_columns(system: &System) -> Vec<Column> {
    let w = Words::of(system);
    let [q, qd, qdd, _] = w.columns;
    let coordinate = [
        Quantity::new(q, Motion::position, 0),
        Quantity::new(qd, Motion::rate, 1),
        Quantity::new(qdd, Motion::acceleration, 2),
    ];
    let mut actuator = vec![Quantity::effort(3)];
    actuator.extend(w.rate.map(|r| Quantity::new(r, Motion::rate, 4)));
    actuator.push(Quantity::new("power", |_| "W", 5));
    if system.robot().is_some() {
        actuator.push(Quantity::new("bending", |_| "N m", 6));
        actuator.push(Quantity::new("axial", |_| "N", 7));
    }
    let mut all = columns(system, &coordinate, &actuator);
    if let System::Mechanism(m) = system {
        let (pose, velocity, motions) = units::platform(m);
        let unit: [fn(Motion) -> &'static str; 2] = [Motion::position, Motion::rate];
        for (field, (symbol, names)) in [("platform", pose), ("platform_velocity", velocity)]
            .into_iter()
            .enumerate()
        {
            for (index, (name, &motion)) in names.iter().zip(&motions).enumerate() {
                all.push(Column {
                    header: format!(
                        "{} ({})",
                        crate::identify::column_name(symbol, name),
                        unit[field](motion)
                    ),
                    field: 8 + field,
                    index,
                });
            }
        }
    }
    all
}

/// The simulation CSV's columns: position, desired position and error, then each effort.
fn simulation_columns(system: &System) -> Vec<Column> {
    let [q, _, _, desired] = Words::of(system).columns;
    columns(
        system,
        &[
            Quantity::new(q, Motion::position, 0),
            Quantity::new(desired, Motion::position, 1),
            Quantity::new("error", Motion::position, 2),
        ],
        &[Quantity::effort(3)],
    )
}

/// The numbers a run of `rows` CSV rows writes (its columns and the time).
pub fn csv_values(system: &System, simulation: bool, rows: f64) -> f64 {
    let columns = if simulation {
        simulation_columns(system)
    } else {
        analysis_columns(system)
    };
    rows * (columns.len() + 1) as f64
}

/// A CSV file written row by row; the first write error is kept and reported at the end.
struct Csv {
    path: PathBuf,
    file: BufWriter<std::fs::File>,
    columns: Vec<Column>,
    line: String,
    error: Option<std::io::Error>,
}

impl Csv {
    fn create(path: PathBuf, columns: Vec<Column>) -> Result<Csv, Failure> {
        let file = std::fs::File::create(&path)
            .map(BufWriter::new)
            .map_err(|e| cannot_write(&path, e))?;
        let mut csv = Csv {
            path,
            file,
            columns,
            line: String::from("t (s)"),
            error: None,
        };
        for c in &csv.columns {
            write!(csv.line, ",{}", c.header).expect("writing to a String");
        }
        csv.flush_line();
        Ok(csv)
    }

    fn row(&mut self, t: f64, fields: &[&[f64]]) {
        self.line.clear();
        write!(self.line, "{}", csv_number(t)).expect("writing to a String");
        for c in &self.columns {
            write!(self.line, ",{}", csv_number(fields[c.field][c.index]))
                .expect("writing to a String");
        }
        self.flush_line();
    }

    fn flush_line(&mut self) {
        if let Err(e) = writeln!(self.file, "{}", self.line) {
            self.error.get_or_insert(e);
        }
    }

    fn finish(mut self) -> Result<PathBuf, Failure> {
        match self.error.take() {
            Some(e) => Err(cannot_write(&self.path, e)),
            None => self
                .file
                .flush()
                .map_err(|e| cannot_write(&self.path, e))
                .map(|()| self.path),
        }
    }
}

/// A CSV cell: every digit that round-trips, an exponent below 1e-5 (not 26 decimals for
/// 2e-9), and no negative zero.
fn csv_number(x: f64) -> String {
    if x == 0.0 {
        "0".to_owned()
    } else {
        crate::diag::number(x)
    }
}

fn cannot_write(path: &Path, e: std::io::Error) -> Failure {
    Failure::invalid(format!("{}: error: cannot write: {e}", path.display()))
}

/// A progress line on stderr at every tenth of a long run.
struct Progress {
    total: usize,
    next: usize,
    what: &'static str,
}

impl Progress {
    fn new(total: usize, what: &'static str) -> Self {
        Progress {
            total,
            next: total / 10,
            what,
        }
    }

    fn tick(&mut self, done: usize) {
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

/// Plot series of several kinds, one per coordinate or actuator, thinned to about
/// [`PLOT_POINTS`].
struct Plots {
    stride: usize,
    series: Vec<Vec<Vec<(f64, f64)>>>,
}

impl Plots {
    fn new(samples: usize) -> Self {
        Plots {
            stride: samples.div_ceil(PLOT_POINTS).max(1),
            series: Vec::new(),
        }
    }

    fn push(&mut self, k: usize, t: f64, values: &[&[f64]]) {
        if self.series.is_empty() {
            self.series = values.iter().map(|v| vec![Vec::new(); v.len()]).collect();
        }
        if k.is_multiple_of(self.stride) {
            for (kind, v) in values.iter().enumerate() {
                for (i, &x) in v.iter().enumerate() {
                    self.series[kind][i].push((t, x));
                }
            }
        }
    }

    /// Draws each plot into `dir`; returns the files.
    fn draw(&self, dir: &Path, system: &str, plots: &[Plot<'_>]) -> Result<Vec<PathBuf>, Failure> {
        let mut files = Vec::new();
        for plot in plots {
            let points = self.series.get(plot.kind);
            let series: Vec<Series<'_>> = plot
                .panels
                .iter()
                .filter_map(|&(i, label, unit)| {
                    let points = points?.get(i)?;
                    Some(Series {
                        label,
                        unit,
                        points,
                    })
                })
                .collect();
            let path = dir.join(plot.file);
            chart(&path, &format!("{system} — {}", plot.title), &series)
                .map_err(Failure::invalid)?;
            files.push(path);
        }
        Ok(files)
    }
}

/// One SVG of plot series of kind `kind`: for each panel, the series' index, name and unit.
struct Plot<'a> {
    file: &'a str,
    title: String,
    kind: usize,
    panels: Vec<(usize, &'a str, &'static str)>,
}

impl<'a> Plot<'a> {
    /// A panel for each of `names`, in the unit `unit` gives for what it moves.
    fn each(
        file: &'a str,
        title: &str,
        kind: usize,
        names: &'a [String],
        motions: &[Motion],
        unit: fn(Motion) -> &'static str,
    ) -> Self {
        Plot {
            file,
            title: title.to_owned(),
            kind,
            panels: (names.iter().zip(motions).enumerate())
                .map(|(i, (n, &m))| (i, n.as_str(), unit(m)))
                .collect(),
        }
    }

    /// The actuator efforts of kind `kind`, one SVG per unit: torques (N m) in `files[0]`,
    /// forces (N) in `files[1]`; a unit no actuator has gets no file.
    fn efforts(
        files: [&'a str; 2],
        title: &str,
        kind: usize,
        names: &'a [String],
        motions: &[Motion],
    ) -> Vec<Self> {
        let torque = |m: Motion| m.effort() == Motion::Angle.effort();
        [(files[0], true, "torques"), (files[1], false, "forces")]
            .into_iter()
            .map(|(file, torques, what)| Plot {
                file,
                title: format!("{title} {what}"),
                kind,
                panels: (names.iter().zip(motions).enumerate())
                    .filter(|(_, (_, m))| torque(**m) == torques)
                    .map(|(i, (n, &m))| (i, n.as_str(), m.effort()))
                    .collect(),
            })
            .filter(|p| !p.panels.is_empty())
            .collect()
    }
}

fn stopped(s: &Stopped) -> Failure {
    Failure::invalid(format!(
        "error: at t = {} s the pose x = {:?} has no solution ({:?}); the trajectory leaves the workspace",
        s.t, s.x, s.error
    ))
}

/// The files written, for the summary's last line.
fn wrote(files: &[PathBuf]) -> String {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    match names.split_last() {
        Some((last, [])) => format!("wrote {last}"),
        Some((last, rest)) => format!("wrote {} and {last}", rest.join(", ")),
        None => String::new(),
    }
}

pub fn analyze(inputs: &Inputs, out: &mut dyn Write) -> Result<(), Failure> {
    let Inputs {
        system,
        trajectory,
        out_dir,
    } = inputs;
    let w = Words::of(system);
    let names = actuator_names(system);
    let mut csv = Csv::create(out_dir.join("analysis.csv"), analysis_columns(system))?;
    let mut plots = Plots::new(trajectory.samples());
    let mut progress = Progress::new(trajectory.samples(), "analyze");
    let mut k = 0;
    let mut structure = system.robot().map(Structure::new);
    let runtime = system.mechanism().map(Runtime::new);
    let mut observe = |s: &Instant<'_>| {
        let power: Vec<f64> = s.effort.iter().zip(s.rate).map(|(f, r)| f * r).collect();
        let (bending, axial) = match structure.as_mut() {
            Some(structure) => structure.add(s),
            None => (&[][..], &[][..]),
        };
        // The pose that inverse dynamics accepted has a platform pose; NaN if not.
        let platform = |name: &str| match &runtime {
            Some(rt) => (rt.call(name, s.q, s.qd, s.qdd)).unwrap_or_else(|_| vec![f64::NAN; 6]),
            None => Vec::new(),
        };
        let (pose, velocity) = (platform("platform_pose"), platform("platform_velocity"));
        let fields = [
            s.q, s.qd, s.qdd, s.effort, s.rate, &power, bending, axial, &pose, &velocity,
        ];
        csv.row(s.t, &fields);
        plots.push(k, s.t, &fields[3..]);
        k += 1;
        progress.tick(k);
    };
    let report = match system {
        System::Robot(r) => {
            analysis::analyze(r, &RuntimeDynamics::new(r), trajectory, &mut observe)
        }
        System::Mechanism(_) => {
            let Some(rt) = &runtime else {
                unreachable!("a mechanism's runtime is made above")
            };
            pa::analyze(rt, trajectory, &mut observe).map_err(|s| stopped(&s))?
        }
    };
    let mut files = vec![csv.finish()?];
    let motions = units::actuators(system);
    let platform = system.mechanism().map(units::platform);
    let mut charts = Plot::efforts(w.effort_plots, "actuator", 0, &names, &motions);
    charts.push(Plot::each(
        "velocity.svg",
        "actuator velocities",
        1,
        &names,
        &motions,
        Motion::rate,
    ));
    charts.push(Plot::each(
        "power.svg",
        "actuator power",
        2,
        &names,
        &motions,
        |_| "W",
    ));
    let loads = structure.map(Structure::finish);
    if loads.is_some() {
        charts.push(Plot::each(
            "bending.svg",
            "joint bending moments",
            3,
            &names,
            &motions,
            |_| "N m",
        ));
        charts.push(Plot::each(
            "axial.svg",
            "joint axial forces",
            4,
            &names,
            &motions,
            |_| "N",
        ));
    }
    if let Some((pose, velocity, motions)) = &platform {
        charts.push(Plot::each(
            "platform.svg",
            "platform pose",
            5,
            pose,
            motions,
            Motion::position,
        ));
        charts.push(Plot::each(
            "platform_velocity.svg",
            "platform velocity",
            6,
            velocity,
            motions,
            Motion::rate,
        ));
    }
    files.extend(plots.draw(out_dir, system.name(), &charts)?);
    let mut text = summary(system, &w, trajectory.sample_rate, &report);
    if let Some(loads) = &loads {
        structural(&mut text, loads);
    }
    writeln!(text, "\n{}", wrote(&files)).expect("writing to a String");
    write_out(out, text.trim_end())
}

fn check_text(c: Check) -> String {
    match c {
        Check::NoLimit => "no limit".into(),
        Check::Pass { limit } => format!("ok (<= {limit})"),
        Check::Fail { limit } => format!("FAIL (> {limit})"),
    }
}

/// The joints' structural loads: peak bending moment and axial force.
fn structural(s: &mut String, loads: &[JointLoads]) {
    writeln!(
        s,
        "\n{:<14} {:>30} {:>26}",
        "joint loads", "peak bending moment (N m)", "peak axial force (N)"
    )
    .expect("writing to a String");
    for l in loads {
        writeln!(
            s,
            "{:<14} {:>30} {:>26}",
            l.name,
            peak_text(&l.bending),
            peak_text(&l.axial)
        )
        .expect("writing to a String");
    }
}

fn peak_text(p: &Peak) -> String {
    format!("{:>10.4} @ {:.3} s", p.value, p.time)
}

fn summary(system: &System, w: &Words, sample_rate: f64, report: &Report) -> String {
    let bound = |b: Option<f64>| b.map_or(String::new(), |b| format!(" {b:>16.6}"));
    let mut s = format!(
        "{} `{}`: {} samples over {} s at {} Hz\n\n{:<14} {:<13} {:>24} {:>12} {:>24} {:>24} {:>11}  {:<18} {:<18}{}\n",
        w.kind,
        system.name(),
        report.samples,
        report.duration,
        sample_rate,
        w.actuator,
        "units",
        "peak effort",
        "rms effort",
        "peak speed",
        "peak power (W)",
        "energy (J)",
        "effort limit",
        "velocity limit",
        if report.peak_model.is_some() {
            format!(" {:>16}", "peak model bound")
        } else {
            String::new()
        },
    );
    for (j, m) in report.joints.iter().zip(units::actuators(system)) {
        writeln!(
            s,
            "{:<14} {:<13} {:>24} {:>12.4} {:>24} {:>24} {:>11.4}  {:<18} {:<18}{}",
            j.name,
            format!("{}, {}", m.effort(), m.rate()),
            peak_text(&j.peak_torque),
            j.rms_torque,
            peak_text(&j.peak_speed),
            peak_text(&j.peak_power),
            j.energy,
            check_text(j.effort),
            check_text(j.velocity),
            bound(j.bound),
        )
        .expect("writing to a String");
    }
    extremes(&mut s, system, report);
    electrical(&mut s, report);
    if let Some(m) = &report.peak_model {
        let overall = report
            .joints
            .iter()
            .fold(0.0f64, |a, j| a.max(j.peak_torque.value.abs()));
        writeln!(
            s,
            "\npeak model (paper 000): |f|max <= |D|max |H|max |x''|max + |D|max |K|max\n  = {:.6} x {:.6} x {:.6} + {:.6} x {:.6} = {:.6}, actual |f|max = {:.6} ({})",
            m.d_max,
            m.h_max,
            m.xdd_max,
            m.d_max,
            m.k_max,
            m.bound(),
            overall,
            if overall <= m.bound() { "within the bound" } else { "ABOVE the bound: the velocity terms it drops matter here" }
        )
        .expect("writing to a String");
    }
    writeln!(
        s,
        "\nmechanical energy E (paper 001) = integral of sum {} dt = {:.6} J; peak total power {:.4} W",
        w.power, report.energy, report.peak_power
    )
    .expect("writing to a String");
    let unlimited = report
        .joints
        .iter()
        .filter(|j| j.effort == Check::NoLimit || j.velocity == Check::NoLimit)
        .count();
    let verdict = match (report.passed(), unlimited) {
        (false, _) => format!(
            "some {} exceeds its effort or velocity limit (FAIL above)",
            w.actuator
        ),
        (true, 0) => format!("every {} within its effort and velocity limits", w.actuator),
        (true, k) => format!(
            "no limit exceeded; {k} of {} {}s lack an effort or velocity limit in the description",
            report.joints.len(),
            w.actuator
        ),
    };
    writeln!(s, "{verdict}").expect("writing to a String");
    s
}

/// The DC motors' table, when there are any.
/// Each actuator's most positive and most negative effort with their times, its mean, and
/// the pose at each extreme.
fn extremes(s: &mut String, system: &System, report: &Report) {
    writeln!(
        s,
        "\n{:<14} {:<5} {:>24} {:>24} {:>12}",
        "effort", "unit", "most positive", "most negative", "mean"
    )
    .expect("writing to a String");
    let motions = units::actuators(system);
    for (j, m) in report.joints.iter().zip(&motions) {
        writeln!(
            s,
            "{:<14} {:<5} {:>24} {:>24} {:>12.4}",
            j.name,
            m.effort(),
            peak_text(&j.max_effort),
            peak_text(&j.min_effort),
            j.mean_effort
        )
        .expect("writing to a String");
    }
    let coordinates: Vec<String> = (system.coordinate_names().iter())
        .zip(units::coordinates(system))
        .map(|(n, m)| format!("{n} ({})", m.position()))
        .collect();
    let coordinates = coordinates.join(", ");
    writeln!(s, "\npose at each extreme ({coordinates})").expect("writing to a String");
    for j in &report.joints {
        for (which, p) in [("+", &j.max_effort), ("-", &j.min_effort)] {
            let pose: Vec<String> = p.q.iter().map(|x| format!("{x:.4}")).collect();
            writeln!(
                s,
                "{:<14} {which} @ {:>8.3} s  [{}]",
                j.name,
                p.time,
                pose.join(", ")
            )
            .expect("writing to a String");
        }
    }
}

fn electrical(s: &mut String, report: &Report) {
    let motors: Vec<_> = report
        .joints
        .iter()
        .filter_map(|j| j.electrical.as_ref().map(|e| (j, e)))
        .collect();
    if motors.is_empty() {
        return;
    }
    writeln!(
        s,
        "\n{:<14} {:>24} {:>24} {:>12} {:>12}",
        "DC motor", "peak current (A)", "peak voltage (V)", "drawn (J)", "copper (J)"
    )
    .expect("writing to a String");
    for (j, e) in motors {
        writeln!(
            s,
            "{:<14} {:>24} {:>24} {:>12.4} {:>12.4}",
            j.name,
            peak_text(&e.peak_current),
            peak_text(&e.peak_voltage),
            e.energy,
            e.copper_loss
        )
        .expect("writing to a String");
    }
}

/// The controller's model of `system`: masses and inertias off by `mismatch`, friction left
/// out when `unmodelled_friction`; `None` when it is the plant itself.
fn controller(system: &System, o: &SimulateOptions) -> Option<Plant> {
    if o.mismatch == 0.0 && !o.unmodelled_friction {
        return None;
    }
    let (k, friction) = (o.mismatch, o.unmodelled_friction);
    Some(Plant::new(&match system {
        System::Robot(r) => System::Robot(ctc::controller_model(r, k, friction)),
        System::Mechanism(m) => System::Mechanism(ctc::controller_mechanism(m, k, friction)),
    }))
}

pub fn simulate(inputs: &Inputs, o: &SimulateOptions, out: &mut dyn Write) -> Result<(), Failure> {
    let Inputs {
        system,
        trajectory,
        out_dir,
    } = inputs;
    let w = Words::of(system);
    let (coordinates, names) = (system.coordinate_names(), actuator_names(system));
    let mut csv = Csv::create(out_dir.join("simulation.csv"), simulation_columns(system))?;
    let steps = (trajectory.duration / o.dt).round() as usize;
    let mut plots = Plots::new(steps + 1);
    let mut progress = Progress::new(steps + 1, "simulate");
    let mut peak = vec![0.0f64; names.len()];
    let (mut k, mut failure) = (0, None);
    let gains = Gains {
        kp: o.kp.clone(),
        kd: o.kd.clone(),
    };
    let plant = Plant::new(system);
    let model = controller(system, o);
    let model = model.as_ref().unwrap_or(&plant).dynamics();
    let tracking = ctc::simulate(
        plant.dynamics(),
        model,
        trajectory,
        &gains,
        o.dt,
        &o.offset,
        |s| {
            let f = plant.efforts(s.q, s.tau).unwrap_or_else(|e| {
                failure.get_or_insert(Stopped {
                    t: s.t,
                    x: s.q.to_vec(),
                    error: e,
                });
                vec![f64::NAN; peak.len()]
            });
            for (p, v) in peak.iter_mut().zip(&f) {
                *p = p.max(v.abs());
            }
            csv.row(s.t, &[s.q, s.q_desired, s.error, &f]);
            plots.push(k, s.t, &[s.error, &f]);
            k += 1;
            progress.tick(k);
        },
    );
    let mut files = vec![csv.finish()?];
    if let Some(s) = failure {
        return Err(stopped(&s));
    }
    // A plant that left the workspace stops with NaN: say where the path itself leaves it.
    if let (System::Mechanism(m), false) = (system, tracking.finite) {
        pa::analyze(&Runtime::new(m), trajectory, |_| {}).map_err(|s| stopped(&s))?;
    }
    let mut charts = vec![Plot::each(
        "tracking_error.svg",
        "computed-torque tracking error",
        0,
        &coordinates,
        &units::coordinates(system),
        Motion::position,
    )];
    let motions = units::actuators(system);
    charts.extend(Plot::efforts(
        w.effort_plots,
        "computed-torque actuator",
        1,
        &names,
        &motions,
    ));
    files.extend(plots.draw(out_dir, system.name(), &charts)?);
    let mut s = tracking_table(system, &w, o, &tracking, &names, &peak);
    writeln!(s, "\n{}", wrote(&files)).expect("writing to a String");
    write_out(out, s.trim_end())?;
    if tracking.finite {
        Ok(())
    } else {
        Err(Failure::invalid("error: the simulation diverged"))
    }
}

/// The summary of a simulation: gains and errors per coordinate, peak effort per actuator.
fn tracking_table(
    system: &System,
    w: &Words,
    o: &SimulateOptions,
    tracking: &ctc::Tracking,
    names: &[String],
    peak: &[f64],
) -> String {
    let mut s = format!(
        "{} `{}`: computed-torque control{}, {} RK4 steps of {} s, mismatch {}, friction {}\n\n{:<14} {:<8} {:>8} {:>8} {:>14} {:>14} {:>14}\n",
        w.kind,
        system.name(),
        if system.mechanism().is_some() {
            " in platform coordinates"
        } else {
            ""
        },
        tracking.steps,
        o.dt,
        o.mismatch,
        if o.unmodelled_friction {
            "unmodelled"
        } else {
            "modelled"
        },
        w.coordinate_title,
        "unit",
        "K_P",
        "K_D",
        "max |e|",
        "rms e",
        "final e"
    );
    let motions = units::coordinates(system);
    for (i, (c, m)) in system.coordinate_names().iter().zip(motions).enumerate() {
        writeln!(
            s,
            "{:<14} {:<8} {:>8} {:>8} {:>14.6e} {:>14.6e} {:>14.6e}",
            c,
            m.position(),
            o.kp[i],
            o.kd[i],
            tracking.max_error[i],
            tracking.rms_error[i],
            tracking.final_error[i]
        )
        .expect("writing to a String");
    }
    writeln!(
        s,
        "\n{:<14} {:<8} {:>14}",
        w.actuator,
        "unit",
        format!("peak |{}|", w.effort)
    )
    .expect("writing to a String");
    for ((a, p), m) in names.iter().zip(peak).zip(units::actuators(system)) {
        writeln!(s, "{a:<14} {:<8} {p:>14.6}", m.effort()).expect("writing to a String");
    }
    if !tracking.finite {
        writeln!(
            s,
            "\nthe simulation diverged (state no longer finite); try a smaller --dt or other gains"
        )
        .expect("writing to a String");
    }
    s
}
