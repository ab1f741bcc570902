#include "wind_turbine_inspection/slam/pose_optimizer.h"

#include <cmath>
#include <memory>

#include "wind_turbine_inspection/slam/frame.h"

namespace wti::slam {

namespace {

double chi2(const Intrinsics& k, const double* pose, const PoseObservation& obs) {
  const Eigen::Isometry3d T = fromPoseBlock(pose);
  const Eigen::Vector3d pc = T * obs.point_world;
  if (!(pc.z() > 0.0)) {
    return 1e12;
  }
  const double u = k.fx * pc.x() / pc.z() + k.cx;
  const double v = k.fy * pc.y() / pc.z() + k.cy;
  double e2 = (u - obs.pixel.x()) * (u - obs.pixel.x()) + (v - obs.pixel.y()) * (v - obs.pixel.y());
  if (obs.has_depth) {
    const double ur = u - k.bf / pc.z();
    e2 += (ur - obs.u_right) * (ur - obs.u_right);
  }
  return e2 * obs.inv_sigma2;
}

}  // namespace

PoseOptimizationResult optimizePose(const Eigen::Isometry3d& initial_Tcw, const std::vector<PoseObservation>& observations,
                                    const Intrinsics& k, const OptimizerConfig& config, const CentrePrior* prior) {
  PoseOptimizationResult result;
  result.Tcw = initial_Tcw;
  const size_t n = observations.size();
  result.inlier.assign(n, true);
  if (n < 3) {
    result.inliers = 0;
    result.inlier.assign(n, false);
    return result;
  }
  std::vector<std::unique_ptr<ceres::CostFunction>> costs(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& o = observations[i];
    const double w = std::sqrt(o.inv_sigma2);
    if (o.has_depth) {
      costs[i] = std::make_unique<StereoPoseOnly>(k, o.point_world, o.pixel.x(), o.pixel.y(), o.u_right, w);
    } else {
      costs[i] = std::make_unique<MonoPoseOnly>(k, o.point_world, o.pixel.x(), o.pixel.y(), w);
    }
  }
  ceres::HuberLoss huber_mono(std::sqrt(config.chi2_mono));
  ceres::HuberLoss huber_stereo(std::sqrt(config.chi2_stereo));
  std::unique_ptr<CameraCentrePrior> prior_cost;
  std::unique_ptr<ceres::HuberLoss> huber_prior;
  if (prior != nullptr && prior->centre.allFinite() && prior->sqrt_information.allFinite()) {
    prior_cost = std::make_unique<CameraCentrePrior>(prior->centre, prior->sqrt_information);
    if (prior->huber > 0.0) {
      huber_prior = std::make_unique<ceres::HuberLoss>(prior->huber);
    }
  }
  PoseManifold manifold;
  PoseBlock pose = toPoseBlock(initial_Tcw);
  const PoseBlock initial = pose;

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = config.pose_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;

  int inliers = static_cast<int>(n);
  for (int round = 0; round < config.pose_rounds; ++round) {
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.enable_fast_removal = false;
    ceres::Problem problem(problem_options);
    problem.AddParameterBlock(pose.data(), 7, &manifold);
    const bool robust = round < 2;
    int used = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!result.inlier[i]) {
        continue;
      }
      ceres::LossFunction* loss = nullptr;
      if (robust) {
        loss = observations[i].has_depth ? static_cast<ceres::LossFunction*>(&huber_stereo) : &huber_mono;
      }
      problem.AddResidualBlock(costs[i].get(), loss, pose.data());
      ++used;
    }
    if (used < 3) {
      break;
    }
    if (prior_cost) {
      problem.AddResidualBlock(prior_cost.get(), huber_prior.get(), pose.data());
    }
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    inliers = 0;
    for (size_t i = 0; i < n; ++i) {
      const double limit = observations[i].has_depth ? config.chi2_stereo : config.chi2_mono;
      result.inlier[i] = chi2(k, pose.data(), observations[i]) <= limit;
      inliers += result.inlier[i] ? 1 : 0;
    }
    if (inliers < 10) {
      break;
    }
  }
  bool finite = true;
  for (const double v : pose) {
    finite = finite && std::isfinite(v);
  }
  result.Tcw = fromPoseBlock(finite ? pose.data() : initial.data());
  result.inliers = finite ? inliers : 0;
  return result;
}

int optimizeFramePose(Frame& frame, const OptimizerConfig& config) {
  const Features& f = *frame.features;
  const CameraRig& rig = *f.rig;
  std::vector<PoseObservation> observations;
  std::vector<size_t> index;
  observations.reserve(frame.size());
  for (size_t i = 0; i < frame.size(); ++i) {
    const auto& mp = frame.map_points[i];
    if (!mp || mp->bad) {
      continue;
    }
    PoseObservation o;
    o.point_world = mp->position;
    o.pixel = Eigen::Vector2d(f.keypoints_un[i].pt.x, f.keypoints_un[i].pt.y);
    o.has_depth = f.hasDepth(i);
    o.u_right = f.u_right[i];
    o.inv_sigma2 = f.pyramid->inv_sigma2[f.keypoints_un[i].octave];
    observations.push_back(o);
    index.push_back(i);
  }
  const Intrinsics k{rig.fx, rig.fy, rig.cx, rig.cy, rig.bf};
  const auto result = optimizePose(frame.pose(), observations, k, config,
                                   frame.centre_prior ? &*frame.centre_prior : nullptr);
  frame.setPose(result.Tcw);
  for (size_t j = 0; j < index.size(); ++j) {
    frame.outliers[index[j]] = !result.inlier[j];
  }
  return result.inliers;
}

}  // namespace wti::slam
