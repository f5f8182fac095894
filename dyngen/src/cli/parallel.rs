//! `dyngen analyze` and `dyngen simulate` on a parallel mechanism (a file with a
//! `[mechanism]` table): trajectories in platform coordinates, actuator forces and torques,
//! paper 000's peak model, paper 001's energy, paper 003's computed-torque tracking.

use super::analyze::SimulateOptions;
use super::analyze::{Plots, Progress, create, csv_field, io_error};
use super::{Failure, write_out};
use crate::analysis::ctc::{self, Gains};
use crate::parallel::Mechanism;
use crate::parallel::analysis::{self as pa, Sample};
use crate::parallel::runtime::Runtime;
use std::fmt::Write as _;
use std::io::Write;

pub type Inputs = super::Inputs<Mechanism>;

fn stopped(s: &pa::Stopped) -> Failure {
    Failure::invalid(format!(
        "error: at t = {} s the pose x = {:?} has no solution ({:?}); the trajectory leaves the workspace",
        s.t, s.x, s.error
    ))
}

pub fn analyze(inputs: &Inputs, out: &mut dyn Write) -> Result<(), Failure> {
    let Inputs {
        system: mechanism,
        trajectory,
        out_dir,
    } = inputs;
    let rt = Runtime::new(mechanism);
    let names = mechanism.actuator_names();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let csv_path = out_dir.join("analysis.csv");
    let mut csv = create(&csv_path)?;
    let mut header = String::from("t");
    for c in &mechanism.coordinates {
        write!(header, ",x[{}]", csv_field(c)).expect("writing to a String");
    }
    for a in &names {
        write!(header, ",f[{}],rate[{}]", csv_field(a), csv_field(a)).expect("writing to a String");
    }
    writeln!(csv, "{header}").map_err(io_error(&csv_path))?;
    let samples = trajectory.samples();
    let mut plots = Plots::new(1, names.len(), samples);
    let mut progress = Progress::new(samples, "analyze");
    let (mut k, mut write_error, mut line) = (0, None, String::new());
    let report = pa::analyze(&rt, trajectory, |s: &Sample<'_>| {
        line.clear();
        write!(line, "{}", s.t).expect("writing to a String");
        for v in s.x {
            write!(line, ",{v}").expect("writing to a String");
        }
        for (f, r) in s.f.iter().zip(s.rates) {
            write!(line, ",{f},{r}").expect("writing to a String");
        }
        if let Err(e) = writeln!(csv, "{line}") {
            write_error.get_or_insert(e);
        }
        plots.push(k, s.t, &[s.f]);
        k += 1;
        progress.tick(k);
    })
    .map_err(|s| stopped(&s))?;
    if let Some(e) = write_error {
        return Err(io_error(&csv_path)(e));
    }
    csv.flush().map_err(io_error(&csv_path))?;
    let plot = out_dir.join("actuator_forces.svg");
    let title = format!("{} — actuator forces and torques", mechanism.name);
    plots.draw(0, &plot, &title, "N | N m", &names)?;
    let m = &report.model;
    let mut s = format!(
        "mechanism `{}`: {} samples over {} s\n\n{:<14} {:>14} {:>9} {:>14} {:>16}\n",
        mechanism.name,
        report.samples,
        report.duration,
        "actuator",
        "peak",
        "at t (s)",
        "rms",
        "peak model bound"
    );
    for p in &report.actuators {
        writeln!(
            s,
            "{:<14} {:>14.6} {:>9.4} {:>14.6} {:>16.6}",
            p.name, p.value, p.time, p.rms, p.bound
        )
        .expect("writing to a String");
    }
    let overall = report
        .actuators
        .iter()
        .fold(0.0f64, |a, p| a.max(p.value.abs()));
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
    writeln!(
        s,
        "energy (paper 001): integral of sum |f_a q_a'| dt = {:.6} J, peak power {:.6} W\n\nwrote {} and {}",
        report.energy,
        report.peak_power,
        csv_path.display(),
        plot.display()
    )
    .expect("writing to a String");
    write_out(out, s.trim_end())
}

pub fn simulate(inputs: &Inputs, o: &SimulateOptions, out: &mut dyn Write) -> Result<(), Failure> {
    let Inputs {
        system: mechanism,
        trajectory,
        out_dir,
    } = inputs;
    let rt = Runtime::new(mechanism);
    let coords: Vec<&str> = mechanism.coordinates.iter().map(String::as_str).collect();
    let names = mechanism.actuator_names();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let csv_path = out_dir.join("simulation.csv");
    let mut csv = create(&csv_path)?;
    let mut header = String::from("t");
    for c in &coords {
        for col in ["x", "x_desired", "error"] {
            write!(header, ",{col}[{}]", csv_field(c)).expect("writing to a String");
        }
    }
    for a in &names {
        write!(header, ",f[{}]", csv_field(a)).expect("writing to a String");
    }
    writeln!(csv, "{header}").map_err(io_error(&csv_path))?;
    let steps = (trajectory.duration / o.dt).round() as usize;
    let mut error_plot = Plots::new(1, coords.len(), steps + 1);
    let mut force_plot = Plots::new(1, names.len(), steps + 1);
    let mut progress = Progress::new(steps + 1, "simulate");
    let mut peak = vec![0.0f64; names.len()];
    let (mut k, mut write_error, mut line, mut failure) = (0, None, String::new(), None);
    let gains = Gains {
        kp: o.kp.clone(),
        kd: o.kd.clone(),
    };
    let controller = (o.mismatch != 0.0 || o.unmodelled_friction).then(|| {
        Runtime::new(&ctc::controller_mechanism(
            mechanism,
            o.mismatch,
            o.unmodelled_friction,
        ))
    });
    let model = controller.as_ref().unwrap_or(&rt);
    let tracking = ctc::simulate(&rt, model, trajectory, &gains, o.dt, &o.offset, |s| {
        let f = match rt.actuator_forces(s.q, s.tau) {
            Ok(f) => f,
            Err(e) => {
                failure.get_or_insert((s.t, s.q.to_vec(), e));
                vec![f64::NAN; peak.len()]
            }
        };
        line.clear();
        write!(line, "{}", s.t).expect("writing to a String");
        for i in 0..s.q.len() {
            write!(line, ",{},{},{}", s.q[i], s.q_desired[i], s.error[i])
                .expect("writing to a String");
        }
        for (p, v) in peak.iter_mut().zip(&f) {
            write!(line, ",{v}").expect("writing to a String");
            *p = p.max(v.abs());
        }
        if let Err(e) = writeln!(csv, "{line}") {
            write_error.get_or_insert(e);
        }
        error_plot.push(k, s.t, &[s.error]);
        force_plot.push(k, s.t, &[&f]);
        k += 1;
        progress.tick(k);
    });
    if let Some(e) = write_error {
        return Err(io_error(&csv_path)(e));
    }
    csv.flush().map_err(io_error(&csv_path))?;
    if let Some((t, x, error)) = failure {
        return Err(stopped(&pa::Stopped { t, x, error }));
    }
    // A plant that left the workspace stops with NaN: say where the path itself leaves it.
    if !tracking.finite {
        pa::analyze(&rt, trajectory, |_| {}).map_err(|s| stopped(&s))?;
    }
    let error_svg = out_dir.join("tracking_error.svg");
    let force_svg = out_dir.join("actuator_forces.svg");
    error_plot.draw(
        0,
        &error_svg,
        &format!("{} — computed-torque tracking error", mechanism.name),
        "m | rad",
        &coords,
    )?;
    force_plot.draw(
        0,
        &force_svg,
        &format!("{} — actuator forces", mechanism.name),
        "N | N m",
        &names,
    )?;
    let mut s = tracking_table(mechanism, o, &tracking, &coords, &names, &peak);
    writeln!(
        s,
        "\nwrote {}, {} and {}",
        csv_path.display(),
        error_svg.display(),
        force_svg.display()
    )
    .expect("writing to a String");
    write_out(out, s.trim_end())?;
    if tracking.finite {
        Ok(())
    } else {
        Err(Failure::invalid("error: the simulation diverged"))
    }
}

/// The summary of a mechanism's simulation: gains and errors per coordinate, peak force per
/// actuator.
fn tracking_table(
    mechanism: &Mechanism,
    o: &SimulateOptions,
    tracking: &ctc::Tracking,
    coords: &[&str],
    names: &[&str],
    peak: &[f64],
) -> String {
    let mut s = format!(
        "mechanism `{}`: computed-torque control in platform coordinates, {} RK4 steps of {} s, mismatch {}, friction {}\n\n{:<10} {:>8} {:>8} {:>14} {:>14} {:>14}\n",
        mechanism.name,
        tracking.steps,
        o.dt,
        o.mismatch,
        if o.unmodelled_friction {
            "unmodelled"
        } else {
            "modelled"
        },
        "coordinate",
        "K_P",
        "K_D",
        "max |e|",
        "rms e",
        "final e"
    );
    for (i, c) in coords.iter().enumerate() {
        writeln!(
            s,
            "{:<10} {:>8} {:>8} {:>14.6e} {:>14.6e} {:>14.6e}",
            c,
            o.kp[i],
            o.kd[i],
            tracking.max_error[i],
            tracking.rms_error[i],
            tracking.final_error[i]
        )
        .expect("writing to a String");
    }
    writeln!(s, "\n{:<14} {:>14}", "actuator", "peak |f|").expect("writing to a String");
    for (a, p) in names.iter().zip(peak) {
        writeln!(s, "{a:<14} {p:>14.6}").expect("writing to a String");
    }
    s
}
