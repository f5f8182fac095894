// With run-time parameters the stubs take `params` first too: the description's error is the
// only error.
dyngen_macros::robot!("robots/unknown_parent.toml", parameters = runtime);

fn main() {
    let tau = arm::inverse_dynamics(&arm::PARAMS, &[0.0], &[0.0], &[0.0]);
    let y = arm::regressor(&[0.0], &[0.0], &[0.0]);
    let _ = (tau, y, arm::NPARAMS, arm::BASE_PARAM_NAMES);
}
