// Pinocchio peer benchmark (C++): joint-torque regressor vs RNEA.
//
//   bench_regressor [--states N] [--batches B] [--min-batch-ms T] [--seed S]
//                   [--algos regressor,rnea] ROBOT.pinmodel [...]
//
// Modelled on bench.cpp and sharing its helpers (pinmodel.hpp): same model
// loading (ROBOT.pinmodel written by make_robots.py, checked against the
// Python reference state before timing), same random states (std::mt19937_64,
// q within the URDF limits, v ~ U(-2,2), a ~ U(-5,5), tau ~ U(-10,10)), same
// timing (B batches of >= T ms each over the N states, steady_clock, median
// over batches of ns per call; min, q1, q3 given too) and the same JSON-line
// output format, one object per (robot, algorithm).
//
// Algorithms:
//   regressor  pinocchio::computeJointTorqueRegressor(model, data, q, v, a)
//              -> data.jointTorqueRegressor, nv x 10*(njoints-1), so that
//              tau = Y pi with pi_i = model.inertias[i].toDynamicParameters().
//              The call itself zeroes the whole Y (setZero) each time; that is
//              included in the timing, as it is part of the Pinocchio call.
//   rnea       pinocchio::rnea(model, data, q, v, a)     (same as bench.cpp)
//
// Extra check (line "regressor_check", before timing): over the first
// min(N, 100) benchmark states, Y pi + armature .* a is compared with
// rnea(q, v, a): max |diff| / max(1, max |rnea|).
//
// Build: header-only, g++ -O3 -march=native -DNDEBUG (see build_regressor.sh).

#include "pinmodel.hpp"
#include "pinocchio/algorithm/regressor.hpp"

#ifndef BENCH_MODE
#  ifdef BENCH_LINKED
#    define BENCH_MODE "linked-libpinocchio_default"
#  else
#    define BENCH_MODE "header-only"
#  endif
#endif
#ifndef BENCH_FLAGS
#  define BENCH_FLAGS "?"
#endif

int main(int argc, char ** argv)
{
  int n_states = 1000, batches = 15;
  double min_batch_ms = 20;
  unsigned long seed = 42;
  std::string algos_arg = "regressor,rnea";
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc)
        throw std::runtime_error("missing value for " + s);
      return argv[++i];
    };
    if (s == "--states")
      n_states = std::stoi(next());
    else if (s == "--batches")
      batches = std::stoi(next());
    else if (s == "--min-batch-ms")
      min_batch_ms = std::stod(next());
    else if (s == "--seed")
      seed = std::stoul(next());
    else if (s == "--algos")
      algos_arg = next();
    else if (s == "-h" || s == "--help")
    {
      std::cerr << "usage: bench_regressor [--states N] [--batches B] [--min-batch-ms T] "
                   "[--seed S] [--algos regressor,rnea] ROBOT.pinmodel...\n";
      return 0;
    }
    else
      files.push_back(s);
  }
  std::vector<std::string> algos;
  {
    std::stringstream ss(algos_arg);
    std::string a;
    while (std::getline(ss, a, ','))
      algos.push_back(a);
  }

  int rc = 0;
  for (const auto & path : files)
  {
    PinModelFile pm = load_pinmodel(path);
    const pin::Model & model = pm.model;
    pin::Data data(model);
    const double err = self_check(pm);
    const bool ok = err < 1e-9;
    if (!ok)
      rc = 1;
    std::printf(
      "{\"peer\":\"pinocchio-cpp\",\"pinocchio\":\"%s\",\"mode\":\"%s\",\"robot\":\"%s\","
      "\"nq\":%d,\"nv\":%d,\"check\":\"%s\",\"max_rel_err_vs_python\":%.3e}\n",
      PINOCCHIO_VERSION, BENCH_MODE, pm.name.c_str(), model.nq, model.nv, ok ? "ok" : "FAIL",
      err);
    std::fflush(stdout);
    const std::vector<State> states = make_states(pm, n_states, seed);

    // regressor consistency: Y(q,v,a) pi + armature .* a == rnea(q,v,a)
    {
      Vec pi(10 * (model.njoints - 1));
      for (pin::JointIndex i = 1; i < (pin::JointIndex)model.njoints; ++i)
        pi.segment<10>(10 * (i - 1)) = model.inertias[i].toDynamicParameters();
      double rerr = 0;
      const int nchk = std::min(n_states, 100);
      for (int k = 0; k < nchk; ++k)
      {
        const State & s = states[k];
        const Vec tau_rnea = pin::rnea(model, data, CRef(s.q), CRef(s.v), CRef(s.a));
        const Eigen::MatrixXd Y =
          pin::computeJointTorqueRegressor(model, data, CRef(s.q), CRef(s.v), CRef(s.a));
        const Vec tau_y = Y * pi + model.armature.cwiseProduct(s.a);
        rerr = std::max(
          rerr, (tau_y - tau_rnea).cwiseAbs().maxCoeff()
                  / std::max(1.0, tau_rnea.cwiseAbs().maxCoeff()));
      }
      const bool rok = rerr < 1e-9;
      if (!rok)
        rc = 1;
      std::printf(
        "{\"peer\":\"pinocchio-cpp\",\"pinocchio\":\"%s\",\"mode\":\"%s\",\"robot\":\"%s\","
        "\"nq\":%d,\"nv\":%d,\"regressor_rows\":%ld,\"regressor_cols\":%ld,"
        "\"regressor_check\":\"%s\",\"max_rel_err_Ypi_vs_rnea\":%.3e,\"checked_states\":%d}\n",
        PINOCCHIO_VERSION, BENCH_MODE, pm.name.c_str(), model.nq, model.nv,
        (long)data.jointTorqueRegressor.rows(), (long)data.jointTorqueRegressor.cols(),
        rok ? "ok" : "FAIL", rerr, nchk);
      std::fflush(stdout);
    }

    for (const auto & algo : algos)
    {
      Stats st;
      if (algo == "regressor")
        st = time_algo(
          states,
          [&](const State & s) {
            return pin::computeJointTorqueRegressor(
              model, data, CRef(s.q), CRef(s.v), CRef(s.a))(0, 10 * (model.njoints - 1) - 1);
          },
          batches, min_batch_ms);
      else if (algo == "rnea")
        st = time_algo(
          states,
          [&](const State & s) { return pin::rnea(model, data, CRef(s.q), CRef(s.v), CRef(s.a))[0]; },
          batches, min_batch_ms);
      else
      {
        std::cerr << "unknown algo " << algo << "\n";
        return 2;
      }
      std::printf(
        "{\"peer\":\"pinocchio-cpp\",\"pinocchio\":\"%s\",\"mode\":\"%s\",\"robot\":\"%s\","
        "\"nq\":%d,\"nv\":%d,\"algo\":\"%s\",\"ns_median\":%.2f,\"ns_min\":%.2f,"
        "\"ns_q1\":%.2f,\"ns_q3\":%.2f,\"batches\":%d,\"calls_per_batch\":%ld,"
        "\"states\":%d,\"flags\":\"%s\"}\n",
        PINOCCHIO_VERSION, BENCH_MODE, pm.name.c_str(), model.nq, model.nv, algo.c_str(),
        st.median, st.min, st.q1, st.q3, batches, st.calls_per_batch, n_states, BENCH_FLAGS);
      std::fflush(stdout);
    }
  }
  return rc;
}
