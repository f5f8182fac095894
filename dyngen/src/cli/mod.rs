//! The command-line tool's commands, as a library so tests can run them in-process.
//!
//! Built only with the `cli` feature, so that build-dependency users of dyngen never compile
//! JSON or argument handling.

mod analyze;
mod eval;
mod identify;
mod plot;
mod units;

use crate::generate::{Functions, MAX_LANES, Options, Parameters, ScalarType};
use crate::limits;
use crate::load::{LoadError, LoadOptions, Loaded, load_path_with};
use crate::system::System;
use crate::trajectory::Trajectory;
use crate::trajectory::parse::{Target, load_for};
use std::io::Write;
use std::path::{Path, PathBuf};

const USAGE: &str = "\
dyngen: rigid-body dynamics from robot descriptions

usage:
  dyngen check PATH                      validate a .toml or .urdf description (a robot, or a
                                         parallel mechanism: a file with [mechanism])
  dyngen eval PATH --states STATES.json  evaluate M, C, G, tau (and qdd) as JSON
        [--no-friction]                  leave joint friction out of tau and qdd
        [--backend reference|graph]      the interpreter (default) or the generated graphs
        [--frames]                       also every frame's pose, Jacobian, velocity and
                                         J'qd (a robot's links and [[frame]]s)
        [--derivatives]                  also d tau/d q, d tau/d qd and, for states with
                                         tau, d qdd/d q, d qdd/d qd and M^-1 (robots)
        [--wrenches]                     also what each joint transmits from parent to
                                         child: [force xyz, moment xyz], root axes, about
                                         the joint origin (robots)
        [--state-model]                  also paper 004's x' = A(x) + B(x) u at x = (q, qd, p):
                                         A(x) and B(x), the states' \"p\" the hydraulic
                                         joints' load pressures (robots with drives)
  dyngen generate PATH [--scalar f64|f32|both] [--module NAME] [-o FILE | --check FILE]
        [--functions default|all|NAME,..] write the generated Rust module; default: every
                                         function, the derivatives only up to 12 DOF
        [--lanes N]                      also a `batch` module: the functions over N states
                                         per call (1 to 64; 4 or 8 suit AVX2 and AVX-512)
        [--parameters constant|runtime]  runtime: the inertias and drive constants as a first
                                         argument params: &[T; NPARAMS] (robots)
                                         --check FILE: exit 1, saying where, when the committed
                                         FILE is not what these options generate now
  dyngen stats PATH                      operation counts of every generated function
  dyngen identify PATH DATA.csv [--validate HELDOUT.csv] [--json] [-o FILE] [--cutoff HZ]
                                         base parameters from measured torques (weighted least
                                         squares): DATA.csv has t, q[J], tau[J] and optionally
                                         qd[J], qdd[J] (else derived from q, low-passed at HZ,
                                         default 10), each header may end in a unit
                                         (`tau[J] (N m)`, as simulate writes them); -o writes
                                         them and standard parameters that give them (JSON)
  dyngen excite PATH [--duration S] [--harmonics K] [--sample-rate HZ] [--iterations N] [-o FILE]
                                         an exciting trajectory for identification: a Fourier
                                         series per joint (K harmonics of 1/S Hz; defaults 10 s,
                                         5) within the joint limits, chosen to lower the
                                         condition number of the base regressor
  dyngen analyze PATH TRAJECTORY [--out DIR] [--max-samples N] [--max-csv N]
                                         peak, extremes of each sign (time, pose), mean, RMS,
                                         power, energy and limit check per actuator,
                                         a robot's peak bending moment and axial force per
                                         joint; writes DIR/analysis.csv (headers like
                                         `tau[joint1] (N m)`) and torque (force, for prismatic
                                         joints), velocity, power, bending and axial plots
                                         (.svg, a panel per joint); DIR defaults to
                                         target/dyngen/ROBOT;
                                         runs of more than N samples (default 1e7), or whose
                                         CSV would hold more than --max-csv numbers (5e8),
                                         are refused
  dyngen simulate PATH TRAJECTORY --controller ctc [--kp K] [--kd K] [--dt S]
        [--mismatch R] [--unmodelled-friction] [--offset Q] [--out DIR] [--max-samples N]
        [--max-csv N]
                                         computed-torque tracking (RK4); K and Q are one
                                         number or one per joint (comma-separated); defaults
                                         K_P 50, K_D 100 (paper 003), dt 0.001 s, offset 0;
                                         writes DIR/simulation.csv, tracking_error.svg, torque.svg
                                         (and force.svg for prismatic joints)

  On a parallel mechanism, TRAJECTORY moves its platform coordinates ([[coordinate]]
  tables); analyze reports its actuators' forces with paper 000's peak model, and simulate
  tracks in platform coordinates; their effort plots are actuator_forces.svg (N) and
  actuator_torques.svg (N m), and their CSV columns pose[C], pose_rate[C], force[A], ...

  Every command that reads a description also takes
        [--repair-inertia]               replace each inertia tensor no rigid body has by
                                         the nearest physical one, with a warning each
        [--base fixed|floating]          floating: the root link a free body (legged robots,
                                         humanoids), q = [x, y, z, qx, qy, qz, qw, joints],
                                         v = [linear, angular (base frame), joint rates];
                                         default: the description's [robot] base, else fixed;
                                         check, eval, generate and stats take it
  dyngen help [COMMAND]                  this text, or one command's part of it
                                         (also `dyngen COMMAND --help` or `-h`)
  dyngen --version                       the version (also `-V`)

exit status: 0 on success, 1 when the description or input is invalid, 2 on usage errors";

/// A command that did not succeed: what to print on stderr (nothing when empty) and the exit
/// status.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub code: u8,
}

impl Failure {
    /// A usage error; [`run`] adds the command's usage to it.
    fn usage(message: impl Into<String>) -> Self {
        Failure {
            message: format!("error: {}", message.into()),
            code: 2,
        }
    }

    /// Output that could not be written. A reader that stopped early (`dyngen help | head`)
    /// is no failure: the status is 0 and nothing is printed.
    fn output(e: std::io::Error) -> Self {
        match e.kind() {
            std::io::ErrorKind::BrokenPipe => Failure {
                message: String::new(),
                code: 0,
            },
            _ => Failure::invalid(format!("error: cannot write output: {e}")),
        }
    }

    fn invalid(message: impl Into<String>) -> Self {
        Failure {
            message: message.into(),
            code: 1,
        }
    }
}

impl From<LoadError> for Failure {
    fn from(e: LoadError) -> Self {
        Failure::invalid(e.to_string())
    }
}

/// The commands, in the order the usage lists them.
const COMMANDS: [&str; 8] = [
    "check", "eval", "generate", "stats", "identify", "excite", "analyze", "simulate",
];

/// One command's part of the usage: its lines, up to the next command or a blank line.
fn command_usage(command: &str) -> Option<String> {
    if !COMMANDS.contains(&command) {
        return None;
    }
    let start = format!("  dyngen {command} ");
    let mut lines = USAGE.lines().skip_while(|l| !l.starts_with(&start));
    let first = lines.next()?;
    let rest = lines.take_while(|l| !l.is_empty() && !l.starts_with("  dyngen "));
    Some(
        std::iter::once(first)
            .chain(rest)
            .collect::<Vec<_>>()
            .join("\n"),
    )
}

/// What follows a usage error: the command's usage, or the list of commands.
fn usage_hint(command: Option<&str>) -> String {
    match command.and_then(command_usage) {
        Some(usage) => format!("usage:\n{usage}\n\n(`dyngen help` lists every command)"),
        None => format!(
            "commands: {}, help\n(`dyngen help` shows their options, `dyngen --version` the version)",
            COMMANDS.join(", ")
        ),
    }
}

/// Runs one command with its arguments (without the program name), writing results to `out`.
/// `-h` or `--help` among a command's arguments prints that command's usage; a usage error
/// ends with it (or with the list of commands).
pub fn run(args: &[String], out: &mut dyn Write) -> Result<(), Failure> {
    let command = args.first().map(String::as_str);
    let result = match command {
        None => Err(Failure::usage("no command given")),
        Some(command) => run_command(command, &args[1..], out),
    };
    result.map_err(|mut f| {
        if f.code == 2 {
            f.message = format!("{}\n\n{}", f.message, usage_hint(command));
        }
        f
    })
}

/// Help, the version, or a command.
fn run_command(command: &str, rest: &[String], out: &mut dyn Write) -> Result<(), Failure> {
    match command {
        "help" | "--help" | "-h" => match rest.first().map(|c| (c, command_usage(c))) {
            None => write_out(out, USAGE),
            Some((_, Some(usage))) => write_out(out, &format!("usage:\n{usage}")),
            Some((other, None)) => Err(Failure::usage(format!("no command {other:?} to describe"))),
        },
        "--version" | "-V" => write_out(out, &format!("dyngen {}", env!("CARGO_PKG_VERSION"))),
        _ => match command_usage(command) {
            Some(usage) if rest.iter().any(|a| a == "-h" || a == "--help") => {
                write_out(out, &format!("usage:\n{usage}"))
            }
            _ => dispatch(command, rest, out),
        },
    }
}

/// `--base fixed|floating`: whether to float the root link whatever the description says.
fn base_option(args: &mut Args<'_>) -> Result<bool, Failure> {
    match args.value("--base")?.as_deref() {
        None | Some("fixed") => Ok(false),
        Some("floating") => Ok(true),
        Some(other) => Err(Failure::usage(format!(
            "--base {other:?}: choose fixed or floating"
        ))),
    }
}

/// Runs a command (its usage errors without the usage: [`run`] adds it, or the list of
/// commands for an unknown one).
fn dispatch(command: &str, rest: &[String], out: &mut dyn Write) -> Result<(), Failure> {
    let mut args = Args::new(rest);
    let how = &LoadOptions {
        repair_inertia: args.flag("--repair-inertia"),
        floating_base: base_option(&mut args)?,
    };
    match command {
        "check" => {
            let path = args.path()?;
            args.finish()?;
            check(&path, how, out)
        }
        "eval" => {
            let states = args
                .value("--states")?
                .ok_or_else(|| Failure::usage("eval needs --states STATES.json"))?;
            let friction = !args.flag("--no-friction");
            let frames = args.flag("--frames");
            let derivatives = args.flag("--derivatives");
            let wrenches = args.flag("--wrenches");
            let state_model = args.flag("--state-model");
            let backend = match args.value("--backend")?.as_deref() {
                None | Some("reference") => eval::Backend::Reference,
                Some("graph") => eval::Backend::Graph,
                Some(other) => {
                    return Err(Failure::usage(format!(
                        "--backend takes reference or graph, not {other:?}"
                    )));
                }
            };
            let path = args.path()?;
            args.finish()?;
            let options = eval::EvalOptions {
                load: *how,
                friction,
                backend,
                frames,
                derivatives,
                wrenches,
                state_model,
            };
            eval::eval(&path, Path::new(&states), &options, out)
        }
        "generate" => {
            let scalar = match args.value("--scalar")?.as_deref() {
                None | Some("f64") => ScalarType::F64,
                Some("f32") => ScalarType::F32,
                Some("both") => ScalarType::Both,
                Some(other) => {
                    return Err(Failure::usage(format!(
                        "--scalar takes f64, f32 or both, not {other:?}"
                    )));
                }
            };
            let module = args.value("--module")?;
            let output = match (args.value("-o")?, args.value("--check")?) {
                (Some(_), Some(_)) => {
                    return Err(Failure::usage(
                        "-o writes the module and --check compares it with a file: give one",
                    ));
                }
                (Some(file), None) => Some(Output::Write(PathBuf::from(file))),
                (None, Some(file)) => Some(Output::Check(PathBuf::from(file))),
                (None, None) => None,
            };
            let functions = match args.value("--functions")?.as_deref() {
                None | Some("default") => Functions::Default,
                Some("all") => Functions::All,
                Some(list) => Functions::Only(
                    list.split(',')
                        .map(|f| f.trim().to_owned())
                        .filter(|f| !f.is_empty())
                        .collect(),
                ),
            };
            let lanes = match args.value("--lanes")? {
                None => None,
                Some(n) => match n.parse::<usize>() {
                    Ok(n) if (1..=MAX_LANES).contains(&n) => Some(n),
                    _ => {
                        return Err(Failure::usage(format!(
                            "--lanes takes a count of states per batch call from 1 to {MAX_LANES}, not {n:?}"
                        )));
                    }
                },
            };
            let parameters = match args.value("--parameters")?.as_deref() {
                None | Some("constant") => Parameters::Constant,
                Some("runtime") => Parameters::Runtime,
                Some(other) => {
                    return Err(Failure::usage(format!(
                        "--parameters takes constant or runtime, not {other:?}"
                    )));
                }
            };
            let path = args.path()?;
            args.finish()?;
            generate(
                &path,
                how,
                Options {
                    scalar,
                    module,
                    functions,
                    lanes,
                    parameters,
                    ..Options::default()
                },
                output,
                out,
            )
        }
        "stats" => {
            let path = args.path()?;
            args.finish()?;
            stats(&path, how, out)
        }
        "analyze" => {
            let out_dir = args.value("--out")?.map(PathBuf::from);
            let max = max_samples(&mut args)?;
            let max_csv = max_csv(&mut args)?;
            let path = args.path()?;
            let trajectory = args.positional("TRAJECTORY file")?;
            args.finish()?;
            let inputs = Inputs::new(&path, how, &trajectory, out_dir)?;
            let t = &inputs.trajectory;
            let samples = t.duration * t.sample_rate + 1.0;
            within(samples, max, "samples of the trajectory")?;
            within_csv(analyze::csv_values(&inputs.system, false, samples), max_csv)?;
            analyze::analyze(&inputs, out)
        }
        "simulate" => simulate(args, how, out),
        "excite" => {
            let duration = number(args.value("--duration")?, "--duration", 10.0)?;
            let harmonics = number(args.value("--harmonics")?, "--harmonics", 5.0)?;
            let rate = number(args.value("--sample-rate")?, "--sample-rate", 200.0)?;
            let iterations = number(args.value("--iterations")?, "--iterations", 400.0)?;
            let output = args.value("-o")?.map(PathBuf::from);
            let path = args.path()?;
            args.finish()?;
            for (value, key, what) in [
                (duration, "--duration", "a period in seconds"),
                (rate, "--sample-rate", "samples per second"),
            ] {
                if !(value > 0.0 && value <= 1e6) {
                    return Err(Failure::usage(format!(
                        "{key} is {what}, above zero, not {value}"
                    )));
                }
            }
            let count = |value: f64, key: &str, max: f64| {
                if value.fract() == 0.0 && (1.0..=max).contains(&value) {
                    Ok(value as usize)
                } else {
                    Err(Failure::usage(format!(
                        "{key} is a whole number from 1 to {max}, not {value}"
                    )))
                }
            };
            let harmonics = count(harmonics, "--harmonics", 50.0)?;
            let iterations = count(iterations, "--iterations", 1e6)?;
            let system = load(&path, how)?;
            fixed_base_only(&system, &path, "excite")?;
            let Some(robot) = system.robot() else {
                return Err(Failure::invalid(format!(
                    "{}: error: excite works on a serial robot; `{}` is a parallel mechanism",
                    path.display(),
                    system.name()
                )));
            };
            let model = crate::algo::prepare::Model::new(robot);
            let e = crate::identify::excite(robot, &model, duration, harmonics, rate, iterations);
            let text = crate::identify::trajectory_toml(robot, &e);
            match output {
                Some(file) => std::fs::write(&file, text).map_err(|e| {
                    Failure::invalid(format!("{}: error: cannot write: {e}", file.display()))
                }),
                None => write_out(out, &text),
            }
        }
        "identify" => {
            let validate = args.value("--validate")?.map(PathBuf::from);
            let json = args.flag("--json");
            let output = args.value("-o")?.map(PathBuf::from);
            let cutoff = number(
                args.value("--cutoff")?,
                "--cutoff",
                crate::identify::DEFAULT_CUTOFF,
            )?;
            if !(cutoff > 0.0 && cutoff.is_finite()) {
                return Err(Failure::usage(format!(
                    "--cutoff is a low-pass frequency in Hz above zero, not {cutoff}"
                )));
            }
            let path = args.path()?;
            let data = args.positional("DATA.csv file")?;
            args.finish()?;
            let options = identify::IdentifyOptions {
                load: *how,
                data,
                validate,
                json,
                output,
                cutoff,
            };
            identify::identify(&path, &options, out)
        }
        other => Err(Failure::usage(format!("unknown command {other:?}"))),
    }
}

/// `dyngen simulate`: its options checked before anything is loaded or run.
fn simulate(mut args: Args<'_>, how: &LoadOptions, out: &mut dyn Write) -> Result<(), Failure> {
    match args.value("--controller")?.as_deref() {
        Some("ctc") => {}
        Some(other) => {
            return Err(Failure::usage(format!(
                "--controller takes ctc (computed torque), not {other:?}"
            )));
        }
        None => return Err(Failure::usage("simulate needs --controller ctc")),
    }
    let kp = args.value("--kp")?;
    let kd = args.value("--kd")?;
    let offset = args.value("--offset")?;
    let dt = number(args.value("--dt")?, "--dt", 1e-3)?;
    let mismatch = number(args.value("--mismatch")?, "--mismatch", 0.0)?;
    let unmodelled_friction = args.flag("--unmodelled-friction");
    let max = max_samples(&mut args)?;
    let max_csv = max_csv(&mut args)?;
    let out_dir = args.value("--out")?.map(PathBuf::from);
    let path = args.path()?;
    let trajectory = args.positional("TRAJECTORY file")?;
    args.finish()?;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(Failure::usage(format!(
            "--dt must be a positive step in seconds, not {dt}"
        )));
    }
    if !(mismatch > -1.0 && mismatch.is_finite()) {
        return Err(Failure::usage(format!(
            "--mismatch is the controller's relative mass error, above -1, not {mismatch}"
        )));
    }
    let inputs = Inputs::new(&path, how, &trajectory, out_dir)?;
    let steps = inputs.trajectory.duration / dt + 1.0;
    within(steps, max, "steps of --dt")?;
    within_csv(analyze::csv_values(&inputs.system, true, steps), max_csv)?;
    let n = inputs.system.dof();
    let options = analyze::SimulateOptions {
        kp: per_joint(kp, "--kp", 50.0, n)?,
        kd: per_joint(kd, "--kd", 100.0, n)?,
        dt,
        mismatch,
        unmodelled_friction,
        offset: per_joint(offset, "--offset", 0.0, n)?,
    };
    analyze::simulate(&inputs, &options, out)
}

/// Refuses a robot with a floating base or mimic joints for `command`: the analyses,
/// simulation and identification work on fixed-base robots without mimics, and on mechanisms.
fn fixed_base_only(system: &System, path: &Path, command: &str) -> Result<(), Failure> {
    let Some(robot) = system.robot() else {
        return Ok(());
    };
    let why = match (robot.floating(), robot.mimics().first()) {
        (Some(_), _) => "has a floating base".to_owned(),
        (None, Some(mimic)) => format!("has mimic joints (here {mimic:?})"),
        (None, None) => return Ok(()),
    };
    Err(Failure::invalid(format!(
        "{}: error: {command} works on fixed-base robots without mimic joints and on mechanisms; `{}` {why} (check, eval, generate and stats take it)",
        path.display(),
        robot.name
    )))
}

/// Loads a description, printing its warnings on stderr.
fn load(path: &Path, how: &LoadOptions) -> Result<System, Failure> {
    let Loaded { system, warnings } = load_path_with(path, how)?;
    if !warnings.is_empty() {
        eprintln!("{warnings}");
    }
    Ok(system)
}

/// What `analyze` and `simulate` work on: the system, its trajectory, the output folder.
pub struct Inputs {
    pub system: System,
    pub trajectory: Trajectory,
    pub out_dir: PathBuf,
}

impl Inputs {
    fn new(
        path: &Path,
        how: &LoadOptions,
        trajectory: &Path,
        out_dir: Option<PathBuf>,
    ) -> Result<Inputs, Failure> {
        let system = load(path, how)?;
        fixed_base_only(&system, path, "analyze or simulate")?;
        let trajectory = load_for(trajectory, &Target::of(&system))
            .map_err(|e| Failure::invalid(e.to_string()))?;
        let out_dir = out_dir.unwrap_or_else(|| Path::new("target/dyngen").join(system.name()));
        std::fs::create_dir_all(&out_dir).map_err(|e| {
            Failure::invalid(format!(
                "{}: error: cannot create the output folder: {e}",
                out_dir.display()
            ))
        })?;
        Ok(Inputs {
            system,
            trajectory,
            out_dir,
        })
    }
}

/// `--max-samples N`: the most samples or steps a run may take.
fn max_samples(args: &mut Args<'_>) -> Result<f64, Failure> {
    let max = number(
        args.value("--max-samples")?,
        "--max-samples",
        limits::MAX_RUN_SAMPLES,
    )?;
    if max < 1.0 {
        return Err(Failure::usage(format!(
            "--max-samples is a positive count, not {max}"
        )));
    }
    Ok(max)
}

/// `--max-csv N`: the most numbers a run may write to its CSV.
fn max_csv(args: &mut Args<'_>) -> Result<f64, Failure> {
    let max = number(
        args.value("--max-csv")?,
        "--max-csv",
        limits::MAX_CSV_VALUES,
    )?;
    if max < 1.0 {
        return Err(Failure::usage(format!(
            "--max-csv is a positive count, not {max}"
        )));
    }
    Ok(max)
}

/// Refuses a run whose CSV would hold more than `max` numbers before it starts.
fn within_csv(values: f64, max: f64) -> Result<(), Failure> {
    if values <= max {
        return Ok(());
    }
    Err(Failure::usage(format!(
        "this run writes {values:.3e} numbers to its CSV (about {:.0} GB); the limit is {max:e} (give --max-csv N to allow more, or a larger --dt or a lower sample rate)",
        values * 19.0 / 1e9
    )))
}

/// Refuses a run of `count` samples or steps above `max` before it starts.
fn within(count: f64, max: f64, what: &str) -> Result<(), Failure> {
    if count <= max {
        return Ok(());
    }
    Err(Failure::usage(format!(
        "this run takes {count:.3e} {what}; the limit is {max:e} (give --max-samples N to allow more, or a larger --dt or a lower sample rate)"
    )))
}

fn check(path: &Path, how: &LoadOptions, out: &mut dyn Write) -> Result<(), Failure> {
    let system = load(path, how)?;
    write_out(
        out,
        &format!("{}: ok: {}", path.display(), system.summary()),
    )
}

/// Where `generate` puts the module: a file, or a comparison with a committed one.
enum Output {
    Write(PathBuf),
    Check(PathBuf),
}

fn generate(
    path: &Path,
    how: &LoadOptions,
    mut options: Options,
    output: Option<Output>,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let system = load(path, how)?;
    options.source = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let generated = crate::generate::generate(&system, &options)
        .map_err(|e| Failure::invalid(format!("{}: error: {e}", path.display())))?;
    for w in &generated.warnings {
        eprintln!("{}: warning: {w}", path.display());
    }
    match output {
        Some(Output::Write(file)) => std::fs::write(&file, generated.code)
            .map_err(|e| Failure::invalid(format!("{}: error: cannot write: {e}", file.display()))),
        Some(Output::Check(file)) => check_generated(path, &file, &generated.code, out),
        None => write!(out, "{}", generated.code).map_err(Failure::output),
    }
}

/// `generate --check FILE`: whether the committed `file` is what generation gives now; when
/// not, exit status 1 and where they part.
fn check_generated(
    path: &Path,
    file: &Path,
    code: &str,
    out: &mut dyn Write,
) -> Result<(), Failure> {
    let committed = std::fs::read_to_string(file)
        .map_err(|e| Failure::invalid(format!("{}: error: cannot read: {e}", file.display())))?;
    if committed == code {
        return write_out(out, &format!("{}: up to date", file.display()));
    }
    let (old, new): (Vec<&str>, Vec<&str>) = (committed.lines().collect(), code.lines().collect());
    let first = (old.iter().zip(&new))
        .position(|(a, b)| a != b)
        .unwrap_or(old.len().min(new.len()));
    let differing =
        (old.iter().zip(&new)).filter(|(a, b)| a != b).count() + old.len().abs_diff(new.len());
    let show = |lines: &[&str]| {
        lines
            .get(first)
            .map_or("(end of file)".to_owned(), |l| format!("{:?}", l.trim()))
    };
    Err(Failure::invalid(format!(
        "{}:{}: error: stale: generating from {} gives another module ({} lines here, {} now; {differing} differ)\n  here: {}\n  now:  {}\n  = help: regenerate it with the same options and `-o {}` in place of `--check`",
        file.display(),
        first + 1,
        path.display(),
        old.len(),
        new.len(),
        show(&old),
        show(&new),
        file.display(),
    )))
}

fn stats(path: &Path, how: &LoadOptions, out: &mut dyn Write) -> Result<(), Failure> {
    let system = load(path, how)?;
    let what = match &system {
        System::Robot(r) => format!(
            "robot `{}`, {} DOF{}",
            r.name,
            r.coordinates(),
            if r.floating().is_some() {
                " on a floating base"
            } else {
                ""
            }
        ),
        System::Mechanism(m) => format!("mechanism `{}`, {} coordinates", m.name, m.dof()),
    };
    let traced = system.trace();
    // The name column fits the longest name (`centroidal_momentum_matrix`), 18 at least.
    let w = traced.iter().map(|t| t.name.len()).fold(18, usize::max);
    let mut text = format!(
        "{}: {what}\n{:<w$} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7}\n",
        path.display(),
        "function",
        "mul",
        "add",
        "neg",
        "div",
        "trig",
        "sqrt",
        "total"
    );
    for t in traced {
        let c = crate::generate::Counts::of(&t.graph, &t.roots(&t.outputs));
        text.push_str(&format!(
            "{:<w$} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>7}\n",
            t.name,
            c.mul,
            c.add,
            c.neg,
            c.div,
            c.trig,
            c.sqrt,
            c.flops()
        ));
    }
    write!(out, "{text}").map_err(Failure::output)
}

fn write_out(out: &mut dyn Write, text: &str) -> Result<(), Failure> {
    writeln!(out, "{text}").map_err(Failure::output)
}

/// A number option, or its default.
fn number(value: Option<String>, key: &str, default: f64) -> Result<f64, Failure> {
    match value {
        None => Ok(default),
        Some(v) => v
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| Failure::usage(format!("{key} takes a number, not {v:?}"))),
    }
}

/// One number for every joint, or a comma-separated list with one per joint.
fn per_joint(
    value: Option<String>,
    key: &str,
    default: f64,
    n: usize,
) -> Result<Vec<f64>, Failure> {
    let Some(v) = value else {
        return Ok(vec![default; n]);
    };
    let items: Vec<f64> = v
        .split(',')
        .map(|x| number(Some(x.to_owned()), key, default))
        .collect::<Result<_, _>>()?;
    match items.len() {
        1 => Ok(vec![items[0]; n]),
        len if len == n => Ok(items),
        len => Err(Failure::usage(format!(
            "{key} has {len} values; give one, or one per joint ({n})"
        ))),
    }
}

/// A small argument reader: positional path, `--key value` options, flags.
struct Args<'a> {
    rest: Vec<&'a str>,
}

impl<'a> Args<'a> {
    fn new(args: &'a [String]) -> Self {
        Args {
            rest: args.iter().map(String::as_str).collect(),
        }
    }

    fn path(&mut self) -> Result<PathBuf, Failure> {
        let at = self
            .rest
            .iter()
            .position(|a| !a.starts_with("--"))
            .ok_or_else(|| Failure::usage("missing PATH of a robot description"))?;
        Ok(PathBuf::from(self.rest.remove(at)))
    }

    fn positional(&mut self, what: &str) -> Result<PathBuf, Failure> {
        let at = self
            .rest
            .iter()
            .position(|a| !a.starts_with("--"))
            .ok_or_else(|| Failure::usage(format!("missing {what}")))?;
        Ok(PathBuf::from(self.rest.remove(at)))
    }

    fn value(&mut self, key: &str) -> Result<Option<String>, Failure> {
        let Some(at) = self.rest.iter().position(|a| *a == key) else {
            return Ok(None);
        };
        if at + 1 >= self.rest.len() {
            return Err(Failure::usage(format!("{key} needs a value")));
        }
        let value = self.rest.remove(at + 1).to_owned();
        self.rest.remove(at);
        Ok(Some(value))
    }

    fn flag(&mut self, key: &str) -> bool {
        match self.rest.iter().position(|a| *a == key) {
            Some(at) => {
                self.rest.remove(at);
                true
            }
            None => false,
        }
    }

    fn finish(self) -> Result<(), Failure> {
        match self.rest.first() {
            Some(extra) => Err(Failure::usage(format!("unexpected argument {extra:?}"))),
            None => Ok(()),
        }
    }
}
