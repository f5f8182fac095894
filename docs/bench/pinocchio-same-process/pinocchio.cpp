// Pinocchio's algorithms behind a C interface, for the Rust bench in this directory: a model
// rebuilt from models/NAME.model (export_models.py), one pinocchio::Data per model, and one
// entry point per algorithm. Header-only Pinocchio, built by build.rs with -O3 -march=native,
// as the peers' harness builds it. Each call leaves its result in the Data, as Pinocchio's
// users read it; `out`, when not null, receives a copy (M mirrored to the full matrix) so the
// bench can check the numbers against dyngen's before it times anything.

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pinocchio/multibody.hpp"
#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/centroidal.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/rnea.hpp"

namespace pin = pinocchio;
using Vec = Eigen::VectorXd;
using In = Eigen::Map<const Eigen::VectorXd>;

struct Robot
{
  pin::Model model;
  pin::Data data;
  explicit Robot(pin::Model m) : model(std::move(m)), data(model) {}
};

static std::vector<double> numbers(std::istringstream & is)
{
  std::vector<double> out;
  std::string token;
  while (is >> token)
    out.push_back(std::strtod(token.c_str(), nullptr));
  return out;
}

static pin::Model::JointModel joint_model(const std::string & kind, const Eigen::Vector3d & axis)
{
  if (kind == "FF")
    return pin::JointModelFreeFlyer();
  if (kind == "RX")
    return pin::JointModelRX();
  if (kind == "RY")
    return pin::JointModelRY();
  if (kind == "RZ")
    return pin::JointModelRZ();
  if (kind == "RU")
    return pin::JointModelRevoluteUnaligned(axis);
  if (kind == "PX")
    return pin::JointModelPX();
  if (kind == "PY")
    return pin::JointModelPY();
  if (kind == "PZ")
    return pin::JointModelPZ();
  if (kind == "PU")
    return pin::JointModelPrismaticUnaligned(axis);
  throw std::runtime_error("unknown joint kind " + kind);
}

static pin::Model load(const std::string & path)
{
  std::ifstream file(path);
  if (!file)
    throw std::runtime_error("cannot open " + path);
  pin::Model model;
  std::string line;
  while (std::getline(file, line))
  {
    std::istringstream is(line);
    std::string key;
    is >> key;
    if (key == "model")
      is >> model.name;
    else if (key == "gravity")
    {
      const auto g = numbers(is);
      model.gravity.linear() << g.at(0), g.at(1), g.at(2);
      model.gravity.angular().setZero();
    }
    else if (key == "joint")
    {
      std::string name, kind;
      int parent;
      is >> name >> kind >> parent;
      const auto x = numbers(is);
      const size_t fixed = 3 + 9 + 3 + 1 + 3 + 6;
      if (x.size() < fixed)
        throw std::runtime_error("short joint line: " + line);
      Eigen::Matrix3d rotation;
      rotation << x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11];
      const Eigen::Vector3d axis(x[0], x[1], x[2]), origin(x[12], x[13], x[14]);
      const Eigen::Vector3d com(x[16], x[17], x[18]);
      Eigen::Matrix<double, 6, 1> tensor;
      tensor << x[19], x[20], x[21], x[22], x[23], x[24];
      const pin::JointIndex id = model.addJoint(
        (pin::JointIndex)parent, joint_model(kind, axis), pin::SE3(rotation, origin), name);
      model.inertias[id] = pin::Inertia(x[15], com, pin::Symmetric3(tensor));
      const int nv = model.joints[id].nv();
      if (x.size() != fixed + (size_t)nv)
        throw std::runtime_error("armature count in: " + line);
      for (int k = 0; k < nv; ++k)
        model.armature[model.joints[id].idx_v() + k] = x[fixed + k];
    }
    else if (!key.empty())
      throw std::runtime_error("unknown line: " + line);
  }
  return model;
}

template<typename M>
static void copy(const Eigen::MatrixBase<M> & m, double * out)
{
  if (out)
    Eigen::Map<Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(out, m.rows(), m.cols()) = m;
}

extern "C" {

// The robot of `path` (nq, nv written), or null with the reason on stderr.
void * pin_load(const char * path, int * nq, int * nv)
{
  try
  {
    auto * robot = new Robot(load(path));
    *nq = robot->model.nq;
    *nv = robot->model.nv;
    return robot;
  }
  catch (const std::exception & e)
  {
    std::fprintf(stderr, "pin_load(%s): %s\n", path, e.what());
    return nullptr;
  }
}

void pin_free(void * robot) { delete static_cast<Robot *>(robot); }

// crba (upper triangle, Convention::LOCAL or WORLD); `out` gets the mirrored full matrix.
void pin_crba(void * r, const double * q, int world, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  pin::crba(model, data, In(q, model.nq), world ? pin::Convention::WORLD : pin::Convention::LOCAL);
  if (out)
  {
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    copy(data.M, out);
  }
}

void pin_rnea(void * r, const double * q, const double * v, const double * a, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  copy(pin::rnea(model, data, In(q, model.nq), In(v, model.nv), In(a, model.nv)), out);
}

void pin_aba(void * r, const double * q, const double * v, const double * tau, int world, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  copy(
    pin::aba(
      model, data, In(q, model.nq), In(v, model.nv), In(tau, model.nv),
      world ? pin::Convention::WORLD : pin::Convention::LOCAL),
    out);
}

void pin_gravity(void * r, const double * q, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  copy(pin::computeGeneralizedGravity(model, data, In(q, model.nq)), out);
}

void pin_coriolis(void * r, const double * q, const double * v, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  copy(pin::computeCoriolisMatrix(model, data, In(q, model.nq), In(v, model.nv)), out);
}

// nonLinearEffects: C v + G.
void pin_nle(void * r, const double * q, const double * v, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  copy(pin::nonLinearEffects(model, data, In(q, model.nq), In(v, model.nv)), out);
}

// ccrba's A_G (6 x nv, row-major in `out`).
void pin_ccrba(void * r, const double * q, const double * v, double * out)
{
  auto & [model, data] = *static_cast<Robot *>(r);
  copy(pin::ccrba(model, data, In(q, model.nq), In(v, model.nv)), out);
}
}
