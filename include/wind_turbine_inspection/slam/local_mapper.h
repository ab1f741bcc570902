// Local mapping (ORB-SLAM2's LocalMapping): for each new keyframe, attach its matches as
// observations and update the covisibility graph; cull the recent points that tracking does not
// find again; triangulate new points with its covisible keyframes; fuse duplicates with its
// neighbours; run a local bundle adjustment; cull redundant keyframes. It runs either in its own
// thread (threaded = true) or synchronously, when processAll() is called (deterministic: the
// offline runner and the tests use that).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <list>
#include <memory>
#include <mutex>
#include <thread>

#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/map.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

// What happens to a recently created point when keyframe `current_keyframe_id` is processed.
enum class RecentPointVerdict { KEEP_WATCHING, CULL, MATURE };
// A point is culled when tracking found it in less than min_found_ratio of the frames that should
// have seen it, or when two keyframes later it is still seen by no more than max_obs_to_cull
// observations (3 with depth, 2 without); three keyframes after its creation it is safe.
RecentPointVerdict judgeRecentPoint(const MapPoint& point, uint64_t current_keyframe_id, int max_obs_to_cull,
                                    double min_found_ratio);

// A keyframe is redundant when more than `ratio` of its map points (only its close ones if it has
// depth) are seen by at least three other keyframes at the same or a finer pyramid level.
bool isRedundant(const KeyFrame& kf, double ratio, double close_depth);

struct MappingStats {
  uint64_t keyframes_processed = 0;
  uint64_t points_created = 0;
  uint64_t points_culled = 0;
  uint64_t points_fused = 0;
  uint64_t keyframes_culled = 0;
  uint64_t bundle_adjustments = 0;
  // milliseconds spent in each step, summed over all keyframes
  double ms_insertion = 0.0;  // observations, covisibility, recent point culling
  double ms_triangulation = 0.0;
  double ms_fusion = 0.0;
  double ms_bundle_adjustment = 0.0;
  double ms_keyframe_culling = 0.0;
};

class LocalMapper {
 public:
  LocalMapper(const SlamConfig& config, Map& map);
  ~LocalMapper();
  LocalMapper(const LocalMapper&) = delete;
  LocalMapper& operator=(const LocalMapper&) = delete;

  // Called by the tracker (it holds the map lock; the queue has its own).
  void insertKeyFrame(const std::shared_ptr<KeyFrame>& kf);
  // Idle: nothing queued and nothing being processed.
  bool acceptsKeyFrames() const;
  size_t queued() const;
  void interruptBundleAdjustment() { abort_ba_ = true; }

  // Synchronous mode: processes every queued keyframe now (takes the map lock per step).
  void processAll();
  // Drops the queue and the recent points, waiting for a keyframe in progress (threaded mode).
  // Must be called without the map lock.
  void reset();

  MappingStats stats() const;

 private:
  void run();
  // The next queued keyframe, marked busy; nullptr when the queue is empty (or, waiting, on stop).
  std::shared_ptr<KeyFrame> takeNext(bool wait);
  // Processes a keyframe takeNext gave, then clears busy and wakes whoever waits for the mapper.
  void processTaken(const std::shared_ptr<KeyFrame>& kf);
  void process(const std::shared_ptr<KeyFrame>& kf);
  void processNewKeyFrame(const std::shared_ptr<KeyFrame>& kf);
  void cullRecentPoints(const std::shared_ptr<KeyFrame>& kf);
  void createNewMapPoints(const std::shared_ptr<KeyFrame>& kf);
  void searchInNeighbours(const std::shared_ptr<KeyFrame>& kf);
  void cullKeyFrames(const std::shared_ptr<KeyFrame>& kf);

  SlamConfig config_;
  Map& map_;
  std::list<std::shared_ptr<MapPoint>> recent_points_;

  mutable std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::shared_ptr<KeyFrame>> queue_;
  bool busy_ = false;
  bool stop_ = false;
  std::atomic<bool> abort_ba_{false};
  std::atomic<bool> reset_requested_{false};
  std::thread thread_;

  mutable std::mutex stats_mutex_;
  MappingStats stats_;
};

}  // namespace wti::slam
