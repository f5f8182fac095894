//! Documented limits on input size, so that absurd descriptions give a clear error instead of
//! exhausting memory or time (see docs/RELIABILITY.md).

/// Largest description file read, in bytes.
pub const MAX_FILE_BYTES: usize = 4 * 1024 * 1024;
/// Most moving joints (degrees of freedom) in one robot.
pub const MAX_DOF: usize = 128;
/// Most links, and most joints of any type, in one description.
pub const MAX_ELEMENTS: usize = 1024;
/// Most attributes on one XML element (URDF elements have a handful).
pub const MAX_XML_ATTRIBUTES: usize = 256;
/// Longest robot, link or joint name, in bytes.
pub const MAX_NAME_LEN: usize = 128;
/// Largest magnitude of any number in a description, in SI units: far beyond any robot, and
/// small enough that no product the algorithms form can overflow f64.
pub const MAX_MAGNITUDE: f64 = 1e9;
/// Smallest nonzero value of a quantity that divides the model (drive parameters such as a
/// motor's resistance, a piston's oil volume; a Coulomb smoothing width): with every input
/// within [1e-9, 1e9] the derived constants stay finite in f32 as in f64.
pub const MIN_DIVISOR: f64 = 1e-9;
/// Most samples an analysis, or steps a simulation, runs by default: 1e7 (an hour at
/// 2.8 kHz; about 6 GB of CSV for a 6-DOF robot). `--max-samples` raises it.
pub const MAX_RUN_SAMPLES: f64 = 1e7;
/// Most numbers an analysis or simulation writes to its CSV by default: 5e8, about 10 GB of
/// text (1e7 samples of a 6-DOF robot's analysis are 3.1e8, of a 64-DOF one's 3.2e9).
/// `--max-csv` raises it.
pub const MAX_CSV_VALUES: f64 = 5e8;
