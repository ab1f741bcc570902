// Local bundle adjustment (ORB-SLAM2's LocalBundleAdjustment) with Ceres: the poses of a keyframe
// and its best covisible keyframes and the points they see, against every observation of those
// points; keyframes outside the window that see them hold still (and so does the first keyframe,
// the gauge). A Huber cost first, then the outliers out and a few more iterations without it;
// the observations still out of the chi-square bounds are erased from the map.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>

#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/map.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

struct BundleAdjustmentStats {
  int local_keyframes = 0;
  int fixed_keyframes = 0;
  int points = 0;
  int observations = 0;
  int outliers_erased = 0;
  bool aborted = false;
};

// `lock` holds map.mutex() on entry and on return; it is released while Ceres solves (the data
// are copied in and written back), so a tracker in another thread is only blocked briefly. When
// `abort` turns true the result is dropped.
BundleAdjustmentStats localBundleAdjustment(const std::shared_ptr<KeyFrame>& kf, Map& map,
                                            std::unique_lock<std::mutex>& lock, const MappingConfig& mapping,
                                            const OptimizerConfig& optimizer,
                                            const std::atomic<bool>* abort = nullptr);

}  // namespace wti::slam
