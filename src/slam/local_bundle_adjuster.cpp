#include "wind_turbine_inspection/slam/local_bundle_adjuster.h"

#include <ceres/ceres.h>

#include <array>
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "wind_turbine_inspection/slam/pose_parameterization.h"

namespace wti::slam {

namespace {

struct BaObservation {
  size_t kf;     // index into keyframes
  size_t point;  // index into points
  size_t keypoint;
  double u, v, ur;
  bool has_depth;
  double inv_sigma2;
};

double chi2(const Intrinsics& k, const PoseBlock& pose, const std::array<double, 3>& point, const BaObservation& o,
            bool* in_front) {
  const Eigen::Vector3d pc = fromPoseBlock(pose.data()) * Eigen::Vector3d(point[0], point[1], point[2]);
  *in_front = pc.z() > 0.0;
  if (!*in_front) {
    return 1e12;
  }
  const double u = k.fx * pc.x() / pc.z() + k.cx;
  const double v = k.fy * pc.y() / pc.z() + k.cy;
  double e2 = (u - o.u) * (u - o.u) + (v - o.v) * (v - o.v);
  if (o.has_depth) {
    const double ur = u - k.bf / pc.z();
    e2 += (ur - o.ur) * (ur - o.ur);
  }
  return e2 * o.inv_sigma2;
}

}  // namespace

BundleAdjustmentStats localBundleAdjustment(const std::shared_ptr<KeyFrame>& kf, Map& map,
                                            std::unique_lock<std::mutex>& lock, const MappingConfig& mapping,
                                            const OptimizerConfig& optimizer, const std::atomic<bool>* abort) {
  BundleAdjustmentStats stats;
  if (!kf || kf->bad) {
    return stats;
  }
  // --- gather, under the lock ---
  std::vector<std::shared_ptr<KeyFrame>> keyframes;  // local first, then fixed
  keyframes.push_back(kf);
  kf->ba_local_for_keyframe = kf->id;
  for (const auto& other : kf->bestCovisibles(static_cast<size_t>(mapping.ba_max_local_keyframes))) {
    other->ba_local_for_keyframe = kf->id;
    keyframes.push_back(other);
  }
  const size_t n_local = keyframes.size();
  std::vector<std::shared_ptr<MapPoint>> points;
  for (size_t k = 0; k < n_local; ++k) {
    for (const auto& mp : keyframes[k]->map_points) {
      if (mp && !mp->bad && mp->ba_local_for_keyframe != kf->id) {
        mp->ba_local_for_keyframe = kf->id;
        points.push_back(mp);
      }
    }
  }
  std::map<uint64_t, size_t> kf_index;
  for (size_t k = 0; k < n_local; ++k) {
    kf_index[keyframes[k]->id] = k;
  }
  std::vector<BaObservation> observations;
  for (size_t p = 0; p < points.size(); ++p) {
    for (const auto& [id, obs] : points[p]->observations) {
      auto other = obs.keyframe.lock();
      if (!other || other->bad) {
        continue;
      }
      auto it = kf_index.find(id);
      if (it == kf_index.end()) {
        other->ba_fixed_for_keyframe = kf->id;
        it = kf_index.emplace(id, keyframes.size()).first;
        keyframes.push_back(other);
      }
      const Features& f = *other->features;
      const auto& kp = f.keypoints_un[obs.index];
      observations.push_back(BaObservation{it->second, p, obs.index, kp.pt.x, kp.pt.y, f.u_right[obs.index],
                                           f.hasDepth(obs.index), f.pyramid->inv_sigma2[kp.octave]});
    }
  }
  stats.local_keyframes = static_cast<int>(n_local);
  stats.fixed_keyframes = static_cast<int>(keyframes.size() - n_local);
  stats.points = static_cast<int>(points.size());
  stats.observations = static_cast<int>(observations.size());
  if (points.empty() || observations.empty()) {
    return stats;
  }
  std::vector<PoseBlock> poses(keyframes.size());
  for (size_t k = 0; k < keyframes.size(); ++k) {
    poses[k] = toPoseBlock(keyframes[k]->pose());
  }
  std::vector<std::array<double, 3>> positions(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    positions[p] = {points[p]->position.x(), points[p]->position.y(), points[p]->position.z()};
  }
  std::vector<bool> constant(keyframes.size(), false);
  for (size_t k = 0; k < keyframes.size(); ++k) {
    constant[k] = k >= n_local || keyframes[k]->id == 0;
  }
  const CameraRig& rig = *kf->features->rig;
  const Intrinsics intrinsics{rig.fx, rig.fy, rig.cx, rig.cy, rig.bf};
  // the altimeter's hold on the free keyframes' heights
  std::vector<std::unique_ptr<ceres::CostFunction>> height_priors(n_local);
  std::vector<std::unique_ptr<ceres::LossFunction>> height_huber(n_local);
  for (size_t k = 0; k < n_local; ++k) {
    if (const auto& prior = keyframes[k]->height_prior) {
      height_priors[k] = std::make_unique<CameraCentrePrior>(prior->centre, prior->sqrt_information);
      if (prior->huber > 0.0) {
        height_huber[k] = std::make_unique<ceres::HuberLoss>(prior->huber);
      }
    }
  }

  // --- solve, without the lock ---
  lock.unlock();
  // (u, v) for every observation, u_right in a block of its own for those with depth: all
  // blocks of size 2 (see RightReprojection)
  std::vector<std::unique_ptr<ceres::CostFunction>> costs(observations.size());
  std::vector<std::unique_ptr<ceres::CostFunction>> right_costs(observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    const auto& o = observations[i];
    const double w = std::sqrt(o.inv_sigma2);
    costs[i] = std::make_unique<MonoReprojection>(intrinsics, o.u, o.v, w);
    if (o.has_depth) {
      right_costs[i] = std::make_unique<RightReprojection>(intrinsics, o.ur, w);
    }
  }
  ceres::HuberLoss huber_mono(std::sqrt(optimizer.chi2_mono));
  // the u_right part: what the 3-dof bound leaves beyond the 2-dof one
  ceres::HuberLoss huber_right(std::sqrt(std::max(optimizer.chi2_stereo - optimizer.chi2_mono, 1.0)));
  PoseManifold manifold;
  std::vector<bool> inlier(observations.size(), true);

  auto solve = [&](bool robust, int iterations) {
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    std::vector<bool> pose_added(keyframes.size(), false);
    bool any_variable = false;
    for (size_t i = 0; i < observations.size(); ++i) {
      if (!inlier[i]) {
        continue;
      }
      const auto& o = observations[i];
      if (!pose_added[o.kf]) {
        problem.AddParameterBlock(poses[o.kf].data(), 7, &manifold);
        if (constant[o.kf]) {
          problem.SetParameterBlockConstant(poses[o.kf].data());
        } else {
          any_variable = true;
        }
        pose_added[o.kf] = true;
      }
      problem.AddResidualBlock(costs[i].get(), robust ? &huber_mono : nullptr, poses[o.kf].data(),
                               positions[o.point].data());
      if (right_costs[i]) {
        problem.AddResidualBlock(right_costs[i].get(), robust ? &huber_right : nullptr, poses[o.kf].data(),
                                 positions[o.point].data());
      }
    }
    for (size_t k = 0; k < n_local; ++k) {
      if (pose_added[k] && !constant[k] && height_priors[k]) {
        problem.AddResidualBlock(height_priors[k].get(), height_huber[k].get(), poses[k].data());
      }
    }
    if (problem.NumResidualBlocks() == 0 || iterations <= 0) {
      return;
    }
    (void)any_variable;  // points are always variable
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.max_num_iterations = iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
  };
  auto classify = [&]() {
    int out = 0;
    for (size_t i = 0; i < observations.size(); ++i) {
      const auto& o = observations[i];
      bool in_front = true;
      const double e = chi2(intrinsics, poses[o.kf], positions[o.point], o, &in_front);
      const double limit = o.has_depth ? optimizer.chi2_stereo : optimizer.chi2_mono;
      inlier[i] = in_front && e <= limit;
      out += inlier[i] ? 0 : 1;
    }
    return out;
  };
  solve(true, mapping.ba_iterations_robust);
  const bool aborted_early = abort != nullptr && abort->load();
  if (!aborted_early) {
    classify();
    solve(false, mapping.ba_iterations_refine);
    classify();
  }
  lock.lock();

  // --- write back, under the lock ---
  if (abort != nullptr && abort->load()) {
    stats.aborted = true;
    return stats;
  }
  for (size_t i = 0; i < observations.size(); ++i) {
    if (inlier[i]) {
      continue;
    }
    const auto& o = observations[i];
    auto& point = points[o.point];
    auto& other = keyframes[o.kf];
    if (!point->bad && !other->bad && point->indexIn(other->id) == static_cast<int>(o.keypoint)) {
      map.eraseObservation(point, other);
      ++stats.outliers_erased;
    }
  }
  for (size_t k = 0; k < n_local; ++k) {
    if (!keyframes[k]->bad && !constant[k]) {
      keyframes[k]->setPose(fromPoseBlock(poses[k].data()));
    }
  }
  for (size_t p = 0; p < points.size(); ++p) {
    if (!points[p]->bad) {
      points[p]->position = Eigen::Vector3d(positions[p][0], positions[p][1], positions[p][2]);
      points[p]->updateNormalAndDepth();
    }
  }
  return stats;
}

}  // namespace wti::slam
