// The description's error is the only error: the stub module (its batch module too) keeps the
// calls below compiling.
dyngen_macros::robot!("robots/unknown_parent.toml", lanes = 4);

fn main() {
    let m = arm::mass_matrix(&[0.0; 1]);
    let tau = arm::inverse_dynamics(&[0.0], &[0.0], &[0.0]);
    let b = arm::batch::mass_matrix(&[[0.0; arm::batch::LANES]; 1]);
    let _ = (m, tau, b, arm::DOF);
}
