#include "core/optim/loss.h"

#include <ceres/loss_function.h>
#include <glog/logging.h>

#include <array>
#include <memory>
#include <utility>

namespace calib {
namespace {

constexpr std::array<std::pair<LossType, const char*>, 6> kLossNames = {{
    {LossType::kNone, "none"},
    {LossType::kHuber, "huber"},
    {LossType::kCauchy, "cauchy"},
    {LossType::kSoftL1, "soft_l1"},
    {LossType::kTukey, "tukey"},
    {LossType::kArctan, "arctan"},
}};

}  // namespace

std::optional<LossType> LossTypeFromName(const std::string& name) {
  for (const auto& [type, type_name] : kLossNames) {
    if (name == type_name) return type;
  }
  return std::nullopt;
}

std::string LossTypeName(LossType type) {
  for (const auto& [t, type_name] : kLossNames) {
    if (t == type) return type_name;
  }
  LOG(FATAL) << "unknown LossType " << static_cast<int>(type);
  return "";
}

std::string LossTypeNames() {
  std::string names;
  for (const auto& entry : kLossNames) {
    if (!names.empty()) names += "|";
    names += entry.second;
  }
  return names;
}

ceres::LossFunction* CreateLoss(LossType type, double scale) {
  if (type == LossType::kNone) return nullptr;
  CHECK_GT(scale, 0.0) << "loss scale must be positive";
  switch (type) {
    case LossType::kHuber:
      return new ceres::HuberLoss(scale);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(scale);
    case LossType::kSoftL1:
      return new ceres::SoftLOneLoss(scale);
    case LossType::kTukey:
      return new ceres::TukeyLoss(scale);
    case LossType::kArctan:
      return new ceres::ArctanLoss(scale);
    case LossType::kNone:
      break;
  }
  return nullptr;
}

double RobustWeight(LossType type, double scale, double squared_norm) {
  std::unique_ptr<ceres::LossFunction> loss(CreateLoss(type, scale));
  if (!loss) return 1.0;
  double rho[3];
  loss->Evaluate(squared_norm, rho);
  return rho[1];
}

}  // namespace calib
