//! Which functions a generated module holds: all of the kind's rows, or a choice by name,
//! with the derivatives left out by default on large robots.

/// A function asked for by name that the module does not have, and the names it has.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownFunction {
    pub name: String,
    pub names: Vec<&'static str>,
}

/// Which functions a module holds.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Functions {
    /// Every function, but the derivatives of the dynamics only up to
    /// [`DERIVATIVES_MAX_DOF`] coordinates: their code grows about as DOF^3 (a 12-DOF oblique
    /// chain's take 150k operations, a 24-DOF one's 860k).
    #[default]
    Default,
    /// Every function of the contract.
    All,
    /// These functions, by name.
    Only(Vec<String>),
}

/// The largest robot whose module holds the derivatives by default.
pub const DERIVATIVES_MAX_DOF: usize = 12;

/// The functions whose size grows fastest with the DOF.
const DERIVATIVES: &[&str] = &[
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "state_jacobian",
    "regressor",
    "base_regressor",
];

impl Functions {
    /// Which of `names` (the kind's rows) a system of `dof` coordinates gets, and a warning
    /// when the default left some out; an unknown name is an error.
    pub fn select(
        &self,
        names: &[&'static str],
        dof: usize,
    ) -> Result<(Vec<&'static str>, Option<String>), UnknownFunction> {
        match self {
            Functions::All => Ok((names.to_vec(), None)),
            Functions::Default if dof <= DERIVATIVES_MAX_DOF => Ok((names.to_vec(), None)),
            Functions::Default => {
                let kept: Vec<&str> = names
                    .iter()
                    .copied()
                    .filter(|n| !DERIVATIVES.contains(n))
                    .collect();
                let warning = (kept.len() < names.len()).then(|| {
                    format!(
                        "{dof} coordinates: the derivatives of the dynamics are left out above {DERIVATIVES_MAX_DOF} (their code grows as DOF^3); ask for them with --functions all or by name"
                    )
                });
                Ok((kept, warning))
            }
            Functions::Only(wanted) => {
                for w in wanted {
                    if !names.contains(&w.as_str()) {
                        return Err(UnknownFunction {
                            name: w.clone(),
                            names: names.to_vec(),
                        });
                    }
                }
                Ok((
                    names
                        .iter()
                        .copied()
                        .filter(|n| wanted.iter().any(|w| w == n))
                        .collect(),
                    None,
                ))
            }
        }
    }
}

/// Where a robot's inertial and drive parameters live in the generated code.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Parameters {
    /// Baked in as constants (the fastest code). The functions give the same bits as the
    /// [`Parameters::Runtime`] ones called with `PARAMS`, in f64 and in f32 (but the sign of
    /// an exact zero, `0 * x` being `-0` for a negative `x`): they are those functions with
    /// the parameters folded in exactly, in each precision's arithmetic.
    #[default]
    Constant,
    /// A first argument `params: &[T; NPARAMS]` of every function that depends on them
    /// (payload changes, identified values, domain randomisation); `PARAMS` holds the
    /// description's, and `base_inverse_dynamics(base_params, ..)` is added.
    Runtime,
}
