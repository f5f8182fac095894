// The description's error is the only error: the stub module keeps the calls below compiling.
dyngen_macros::robot!("robots/unknown_parent.toml");

fn main() {
    let m = arm::mass_matrix(&[0.0; 1]);
    let tau = arm::inverse_dynamics(&[0.0], &[0.0], &[0.0]);
    let _ = (m, tau, arm::DOF);
}
