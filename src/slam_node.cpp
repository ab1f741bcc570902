// slam_node: the thin roscpp wrapper around the ROS-free SLAM core (include/wind_turbine_inspection/slam).
//
// Subscribes  ~image_topic (sensor_msgs/Image: rgb8, bgr8, mono8), ~camera_info_topic (intrinsics and
//             distortion; the node waits for it and says so), ~depth_topic (32FC1 metres or 16UC1 mm,
//             matched to the images by exact stamp; "" = monocular)
// Publishes   TF map -> odom (when the driver publishes odom -> base_link) or map -> base_link,
//             /slam/pose (geometry_msgs/PoseStamped, map), /slam/path (nav_msgs/Path),
//             /slam/map_points (sensor_msgs/PointCloud2, map), /slam/state (std_msgs/String:
//             NOT_INITIALISED, OK or LOST), /slam/debug_image (the map points seen in the frame)
// Services    /slam/reset, /slam/save_trajectory (std_srvs/Trigger; TUM into ~trajectory_folder)
// Parameters  ~core (the sections of config/slam.yaml) and the rest of config/slam_node.yaml's
//             slam_node section; docs/slam.md lists them.
//
// The map frame is base_link when the SLAM initialised (DESIGN.md), raised by ~base_height_at_init
// and levelled by the driver's odometry (~level_with_odometry: its roll and pitch then; not for a
// stabilised camera, /drone/frames/camera_stabilised, whose frame is level already):
// T_map_base(t) = T_up * T_bc * T_c0c(t) * T_bc^-1 with T_bc the base -> camera mount (from TF or
// parameters) and T_c0c the core's camera pose. Bad input (NaN / inf / zero depth, depth of another
// size, an image before camera_info, stamps going back) is dropped or tracked without depth, with a
// (throttled) warning; it never stops the node.
#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Header.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <chrono>
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "wind_turbine_inspection/slam/odometry_buffer.h"
#include "wind_turbine_inspection/slam/pinhole_camera.h"
#include "wind_turbine_inspection/slam/slam_config.h"
#include "wind_turbine_inspection/slam/system.h"
#include "wind_turbine_inspection/slam/trajectory.h"

namespace {

using wti::slam::TrackingState;

Eigen::Isometry3d toEigen(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return T;
}

void fill(geometry_msgs::Transform& out, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  out.translation.x = T.translation().x();
  out.translation.y = T.translation().y();
  out.translation.z = T.translation().z();
  out.rotation.x = q.x();
  out.rotation.y = q.y();
  out.rotation.z = q.z();
  out.rotation.w = q.w();
}

void fill(geometry_msgs::Pose& out, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.rotation());
  out.position.x = T.translation().x();
  out.position.y = T.translation().y();
  out.position.z = T.translation().z();
  out.orientation.x = q.x();
  out.orientation.y = q.y();
  out.orientation.z = q.z();
  out.orientation.w = q.w();
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(a.rotation()).slerp(s, Eigen::Quaterniond(b.rotation())).toRotationMatrix();
  T.translation() = (1.0 - s) * a.translation() + s * b.translation();
  return T;
}

std::string stripSlash(const std::string& s) { return !s.empty() && s[0] == '/' ? s.substr(1) : s; }

// XmlRpc value as YAML scalar text (the core's loader checks the types).
std::string yamlScalar(XmlRpc::XmlRpcValue& v) {
  std::ostringstream s;
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      s << std::setprecision(17) << static_cast<double>(v);
      std::string text = s.str();
      if (text.find_first_of(".eEn") == std::string::npos) {
        text += ".0";
      }
      return text;
    }
    case XmlRpc::XmlRpcValue::TypeString:
      return "\"" + static_cast<std::string>(v) + "\"";
    default:
      return "[]";  // rejected by the loader with the key's name
  }
}

// The core's sections (a struct of structs) as the YAML text loadSlamConfig reads, with overrides.
std::string coreYaml(const std::map<std::string, std::map<std::string, std::string>>& sections) {
  std::string text;
  for (const auto& [section, keys] : sections) {
    text += section + ":\n";
    for (const auto& [key, value] : keys) {
      text += "  " + key + ": " + value + "\n";
    }
  }
  return text;
}

void mergeSections(XmlRpc::XmlRpcValue& value, std::map<std::string, std::map<std::string, std::string>>& out,
                   const std::string& where) {
  if (value.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    throw std::runtime_error(where + ": expected a mapping of sections");
  }
  for (auto& [section, keys] : value) {
    if (keys.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
      throw std::runtime_error(where + "/" + section + ": expected a mapping");
    }
    for (auto& [key, v] : keys) {
      out[section][key] = yamlScalar(v);
    }
  }
}

struct Pair {
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::ImageConstPtr depth;  // may be null
};

class SlamNode {
 public:
  SlamNode(ros::NodeHandle& nh, ros::NodeHandle& pnh)
      : nh_(nh), pnh_(pnh), cfg_(pnh, "slam_node"), tf_listener_(tf_buffer_) {
    loadParameters();
    state_pub_ = nh_.advertise<std_msgs::String>("/slam/state", 5, true);
    pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("/slam/pose", 10);
    path_pub_ = nh_.advertise<nav_msgs::Path>("/slam/path", 1, true);
    points_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/slam/map_points", 1, true);
    debug_pub_ = nh_.advertise<sensor_msgs::Image>("/slam/debug_image", 1);
    // one header per image taken from the queue, tracked or not: the simulator's lockstep waits on it
    frame_pub_ = nh_.advertise<std_msgs::Header>("/slam/frame", 10);
    reset_srv_ = nh_.advertiseService("/slam/reset", &SlamNode::onReset, this);
    save_srv_ = nh_.advertiseService("/slam/save_trajectory", &SlamNode::onSave, this);
    info_sub_ = nh_.subscribe(camera_info_topic_, 2, &SlamNode::onCameraInfo, this);
    image_sub_ = nh_.subscribe(image_topic_, 5, &SlamNode::onImage, this, ros::TransportHints().tcpNoDelay());
    if (!depth_topic_.empty()) {
      depth_sub_ = nh_.subscribe(depth_topic_, 5, &SlamNode::onDepth, this, ros::TransportHints().tcpNoDelay());
    }
    state_timer_ = nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { heartbeat(); });
    if (publish_map_to_odom_) {
      odom_timer_ = nh_.createTimer(ros::Duration(1.0 / odom_tf_rate_), [this](const ros::TimerEvent&) { publishMapToOdom(); });
    }
    slow_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / std::max(0.1, map_points_rate_)),
                                      [this](const ros::WallTimerEvent&) { publishMapPointsAndPath(); });
    publishState(TrackingState::NOT_INITIALISED);
    worker_ = std::thread([this] { work(); });
    ROS_INFO_STREAM("slam_node: image " << image_topic_ << ", camera_info " << camera_info_topic_ << ", depth "
                                        << (depth_topic_.empty() ? "(none: monocular)" : depth_topic_) << " ("
                                        << depth_mode_ << ", waiting for depth " << waitPolicyName() << "), TF "
                                        << map_frame_ << " -> " << (publish_map_to_odom_ ? odom_frame_ : base_frame_));
  }

  ~SlamNode() {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      stopping_ = true;
    }
    queue_cv_.notify_all();
    if (worker_.joinable()) {
      worker_.join();
    }
  }

 private:
  enum class WaitForDepth { ALWAYS, UNTIL_INITIALISED, NEVER };

  // --- parameters ---------------------------------------------------------------------------------

  // a string parameter of ~slam_node, `fallback` when missing or empty
  std::string text(const std::string& key, const std::string& fallback) {
    std::string value;
    return cfg_.getParam(key, value) && !value.empty() ? value : fallback;
  }

  void loadParameters() {
    std::string drone_image, drone_info;
    nh_.param<std::string>("/drone/topics/image", drone_image, "/camera/image_raw");
    nh_.param<std::string>("/drone/topics/camera_info", drone_info, "");
    image_topic_ = text("image_topic", drone_image);
    camera_info_topic_ = text("camera_info_topic", !drone_info.empty() && image_topic_ == drone_image
                                                       ? drone_info
                                                       : image_topic_.substr(0, image_topic_.rfind('/') + 1) + "camera_info");
    cfg_.param<std::string>("depth_topic", depth_topic_, "/depth/image");
    std::string synthetic_mode;
    pnh_.param<std::string>("synthetic_depth/mode", synthetic_mode, "scene");
    depth_mode_ = text("depth_mode", synthetic_mode);
    const std::string wait = text("wait_for_depth", "auto");
    map_frame_ = text("map_frame", "map");
    std::string drone_base, drone_odom;
    bool drone_odom_tf = false;
    nh_.param<std::string>("/drone/frames/base", drone_base, "base_link");
    nh_.param<std::string>("/drone/frames/odom", drone_odom, "odom");
    nh_.param<bool>("/drone/frames/driver_publishes_odom_tf", drone_odom_tf, false);
    base_frame_ = text("base_frame", drone_base);
    odom_frame_ = text("odom_frame", drone_odom);
    camera_frame_param_ = text("camera_frame", "");
    // auto, or a boolean
    XmlRpc::XmlRpcValue publish_odom;
    publish_map_to_odom_ = drone_odom_tf;
    if (cfg_.getParam("publish_map_to_odom", publish_odom)) {
      if (publish_odom.getType() == XmlRpc::XmlRpcValue::TypeBoolean) {
        publish_map_to_odom_ = static_cast<bool>(publish_odom);
      } else if (publish_odom.getType() == XmlRpc::XmlRpcValue::TypeString &&
                 static_cast<std::string>(publish_odom) != "auto") {
        publish_map_to_odom_ = static_cast<std::string>(publish_odom) == "true";
      }
    }
    cfg_.param<bool>("publish_tf", publish_tf_, true);
    cfg_.param<double>("transform_tolerance", transform_tolerance_, 0.1);
    cfg_.param<double>("odom_tf_rate", odom_tf_rate_, 20.0);
    cfg_.param<double>("sync_timeout", sync_timeout_, 0.5);
    cfg_.param<int>("queue_size", queue_size_, 2);
    cfg_.param<double>("map_points_rate", map_points_rate_, 1.0);
    cfg_.param<double>("debug_image_rate", debug_image_rate_, 5.0);
    cfg_.param<int>("max_path_poses", max_path_poses_, 20000);
    cfg_.param<double>("base_height_at_init", base_height_at_init_, 0.0);
    cfg_.param<bool>("level_with_odometry", level_with_odometry_, true);
    cfg_.param<bool>("odometry_motion_prior", odometry_motion_prior_, true);
    nh_.param<bool>("/drone/frames/camera_stabilised", camera_stabilised_, false);
    extrinsic_source_ = text("extrinsic_source", "auto");
    cfg_.param<double>("extrinsic_timeout", extrinsic_timeout_, 3.0);
    std::string output_dir;
    nh_.param<std::string>("/inspection/output_dir", output_dir, "");
    const char* ros_home = std::getenv("ROS_HOME");
    const char* home = std::getenv("HOME");
    trajectory_folder_ = text("trajectory_folder", !output_dir.empty() ? output_dir
                                                   : ros_home             ? std::string(ros_home)
                                                   : home                 ? std::string(home) + "/.ros"
                                                                          : std::string("."));
    cfg_.param<double>("time_jump_reset", time_jump_reset_, 1.0);
    odom_tf_rate_ = std::max(1.0, odom_tf_rate_);
    // the mount when TF has none: ~camera_mount_xyz / ~camera_mount_rpy_deg, else /drone/frames/*
    std::vector<double> xyz, rpy;
    if (!cfg_.getParam("camera_mount_xyz", xyz)) {
      nh_.getParam("/drone/frames/camera_mount_xyz", xyz);
    }
    if (!cfg_.getParam("camera_mount_rpy_deg", rpy)) {
      nh_.getParam("/drone/frames/camera_mount_rpy_deg", rpy);
    }
    if (xyz.size() != 3) {
      xyz = {0.0, 0.0, 0.0};
    }
    if (rpy.size() != 3) {
      rpy = {-90.0, 0.0, -90.0};
    }
    const double d2r = M_PI / 180.0;
    param_mount_ = Eigen::Isometry3d::Identity();
    param_mount_.linear() = (Eigen::AngleAxisd(rpy[2] * d2r, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy[1] * d2r, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy[0] * d2r, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
    param_mount_.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    if (extrinsic_source_ != "auto" && extrinsic_source_ != "tf" && extrinsic_source_ != "parameters") {
      ROS_WARN_STREAM("slam_node: ~extrinsic_source " << extrinsic_source_ << " is not auto, tf or parameters: auto");
      extrinsic_source_ = "auto";
    }

    // the core's configuration: ~core (config/slam.yaml), then ~depth_profiles/<depth_mode>
    std::map<std::string, std::map<std::string, std::string>> sections;
    XmlRpc::XmlRpcValue core;
    if (pnh_.getParam("core", core)) {
      mergeSections(core, sections, pnh_.resolveName("core"));
    } else {
      ROS_WARN("slam_node: no ~core parameters (config/slam.yaml): the core's defaults");
    }
    XmlRpc::XmlRpcValue profile;
    if (cfg_.getParam("depth_profiles/" + depth_mode_, profile)) {
      mergeSections(profile, sections, cfg_.resolveName("depth_profiles/" + depth_mode_));
    }
    // which depth the core uses after initialisation follows the depth mode
    bool ground_after_init = false;
    pnh_.param<bool>("synthetic_depth/ground_after_init", ground_after_init, false);
    // (a real depth image: as the core's configuration says)
    if (depth_mode_ == "init_only" || (depth_mode_ == "scene" && !ground_after_init)) {
      sections["depth"]["use_depth_after_init"] = "false";
    } else if (depth_mode_ == "constant" || depth_mode_ == "scene") {
      sections["depth"]["use_depth_after_init"] = "true";
    } else if (depth_mode_ != "true" && depth_mode_ != "none") {
      throw std::runtime_error("depth mode " + depth_mode_ + " is not constant, init_only, scene, true or none");
    }
    config_ = wti::slam::parseSlamConfig(coreYaml(sections), pnh_.resolveName("core"));
    if (depth_topic_.empty() || wait == "never") {
      wait_ = WaitForDepth::NEVER;
    } else if (wait == "always") {
      wait_ = WaitForDepth::ALWAYS;
    } else if (wait == "until_initialised") {
      wait_ = WaitForDepth::UNTIL_INITIALISED;
    } else {
      if (wait != "auto") {
        ROS_WARN_STREAM("slam_node: ~wait_for_depth " << wait << " is not auto, always, until_initialised or never: auto");
      }
      wait_ = config_.depth.use_depth_after_init ? WaitForDepth::ALWAYS : WaitForDepth::UNTIL_INITIALISED;
    }
  }

  const char* waitPolicyName() const {
    switch (wait_) {
      case WaitForDepth::ALWAYS:
        return "on every frame";
      case WaitForDepth::UNTIL_INITIALISED:
        return "until initialised";
      case WaitForDepth::NEVER:
        return "never";
    }
    return "";
  }

  // --- inputs (callback thread) ------------------------------------------------------------------

  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& info) {
    std::lock_guard<std::mutex> lock(camera_mutex_);
    if (camera_ && info->width == static_cast<unsigned>(camera_->width()) &&
        info->height == static_cast<unsigned>(camera_->height())) {
      return;  // the first good one is kept; a different size starts again (below)
    }
    std::vector<double> distortion(info->D.begin(), info->D.end());
    try {
      if (info->width == 0 || info->height == 0 || !(info->K[0] > 0.0) || !(info->K[4] > 0.0)) {
        throw std::invalid_argument("width, height, fx and fy must be positive");
      }
      auto camera = std::make_shared<wti::slam::PinholeCamera>(static_cast<int>(info->width), static_cast<int>(info->height),
                                                               info->K[0], info->K[4], info->K[2], info->K[5], distortion);
      if (camera_) {
        ROS_WARN_STREAM("slam_node: camera_info changed to " << info->width << "x" << info->height << ": starting again");
      } else {
        ROS_INFO_STREAM("slam_node: camera " << info->width << "x" << info->height << " fx " << info->K[0] << " fy "
                                             << info->K[4] << (camera->isDistorted() ? ", distorted" : ""));
      }
      camera_ = camera;
      camera_changed_ = true;
    } catch (const std::exception& e) {
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: unusable camera_info on " << camera_info_topic_ << ": " << e.what());
    }
  }

  bool cameraReady() {
    std::lock_guard<std::mutex> lock(camera_mutex_);
    return static_cast<bool>(camera_);
  }

  bool needDepth() const {
    return wait_ == WaitForDepth::ALWAYS ||
           (wait_ == WaitForDepth::UNTIL_INITIALISED && state_.load() == TrackingState::NOT_INITIALISED);
  }

  void onImage(const sensor_msgs::ImageConstPtr& image) {
    ++images_received_;
    if (!cameraReady()) {
      ++images_before_camera_info_;
      return;  // the heartbeat says we are waiting
    }
    std::lock_guard<std::mutex> lock(sync_mutex_);
    const ros::Time stamp = image->header.stamp;
    if (!last_image_stamp_.isZero() && stamp <= last_image_stamp_) {
      if (stamp + ros::Duration(time_jump_reset_) < last_image_stamp_) {
        ROS_WARN_STREAM("slam_node: image stamps jumped back by " << (last_image_stamp_ - stamp).toSec()
                                                                  << " s (a bag restarted?): starting again");
        restart_requested_ = true;
        pending_.clear();
        depths_.clear();
      } else {
        ++out_of_order_;
        ROS_WARN_STREAM_THROTTLE(2.0, "slam_node: image stamp " << stamp << " is not after " << last_image_stamp_
                                                                << ": dropped (" << out_of_order_ << " so far)");
        return;
      }
    }
    last_image_stamp_ = stamp;
    if (!needDepth()) {
      flushPendingWithoutDepth();
      enqueue({image, nullptr});
      return;
    }
    if (const auto it = depths_.find(stamp); it != depths_.end()) {
      const auto depth = it->second;
      depths_.erase(depths_.begin(), std::next(it));
      dropPendingBefore(stamp);
      enqueue({image, depth});
      return;
    }
    pending_.push_back(image);
    while (!pending_.empty() && (pending_.size() > 30 || pending_.front()->header.stamp + ros::Duration(sync_timeout_) < stamp)) {
      ++no_depth_;
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: no depth on " << depth_topic_ << " with the stamp of image "
                                                              << pending_.front()->header.stamp << ": dropped ("
                                                              << no_depth_ << " so far)");
      pending_.pop_front();
    }
  }

  void onDepth(const sensor_msgs::ImageConstPtr& depth) {
    ++depths_received_;
    std::lock_guard<std::mutex> lock(sync_mutex_);
    const ros::Time stamp = depth->header.stamp;
    for (auto it = pending_.begin(); it != pending_.end(); ++it) {
      if ((*it)->header.stamp == stamp) {
        const auto image = *it;
        no_depth_ += static_cast<long>(std::distance(pending_.begin(), it));
        pending_.erase(pending_.begin(), std::next(it));
        enqueue({image, depth});
        return;
      }
    }
    if (!last_image_stamp_.isZero() && stamp <= last_image_stamp_ && stamp + ros::Duration(sync_timeout_) < last_image_stamp_) {
      return;  // its image has gone
    }
    depths_[stamp] = depth;
    while (depths_.size() > 30) {
      depths_.erase(depths_.begin());
    }
  }

  void dropPendingBefore(const ros::Time& stamp) {
    while (!pending_.empty() && pending_.front()->header.stamp < stamp) {
      ++no_depth_;
      pending_.pop_front();
    }
  }

  void flushPendingWithoutDepth() {
    while (!pending_.empty()) {
      enqueue({pending_.front(), nullptr});
      pending_.pop_front();
    }
  }

  void enqueue(Pair pair) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      queue_.push_back(std::move(pair));
      while (static_cast<int>(queue_.size()) > std::max(1, queue_size_)) {
        queue_.pop_front();
        ++dropped_busy_;
        ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: tracking is slower than the camera: " << dropped_busy_
                                                                                         << " frames dropped so far");
      }
    }
    queue_cv_.notify_one();
  }

  // --- the SLAM (worker thread) ------------------------------------------------------------------

  void work() {
    while (true) {
      Pair pair;
      {
        std::unique_lock<std::mutex> lock(queue_mutex_);
        queue_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
        if (stopping_) {
          return;
        }
        pair = std::move(queue_.front());
        queue_.pop_front();
      }
      try {
        process(pair);
      } catch (const std::exception& e) {
        ROS_ERROR_STREAM_THROTTLE(2.0, "slam_node: frame at " << pair.image->header.stamp << " failed: " << e.what());
      }
      frame_pub_.publish(pair.image->header);
    }
  }

  // The camera in the driver's odometry frame at the image's stamp, for the tracker's motion
  // prediction: the newest odom -> base_link is kept in a short buffer, and the stamp's pose
  // interpolated there or carried ahead of the newest sample (the Bebop's comes at 5 Hz, late).
  std::optional<Eigen::Isometry3d> odometryCamera(const ros::Time& stamp, const Eigen::Isometry3d& T_bc) {
    if (!odometry_motion_prior_ || !publish_map_to_odom_ || odom_frame_.empty()) {
      return std::nullopt;
    }
    try {
      const auto odom = tf_buffer_.lookupTransform(odom_frame_, base_frame_, ros::Time(0));
      const double t = odom.header.stamp.toSec();
      if (const auto newest = odometry_.newestStamp(); newest && t < *newest - time_jump_reset_) {
        odometry_.clear();  // time went back (a bag looped): start again
      }
      odometry_.add(t, toEigen(odom.transform));
    } catch (const tf2::TransformException&) {
      return std::nullopt;  // no odometry yet: the constant-velocity model
    }
    const auto T_ob = odometry_.poseAt(stamp.toSec());
    if (!T_ob) {
      return std::nullopt;
    }
    if (camera_stabilised_) {
      return wti::slam::levelled(*T_ob) * T_bc;  // the crop stays level whatever the body's tilt
    }
    if (!odometry_announced_) {
      odometry_announced_ = true;
      ROS_INFO_STREAM("slam_node: the driver's odometry (" << odom_frame_ << " -> " << base_frame_
                                                           << ") predicts the tracker's motion and holds its height");
    }
    return *T_ob * T_bc;
  }

  std::optional<Eigen::Isometry3d> extrinsic(const std::string& camera_frame, const ros::Time& stamp) {
    if (T_bc_) {
      return T_bc_;
    }
    if (extrinsic_source_ != "parameters") {
      try {
        const auto t = tf_buffer_.lookupTransform(base_frame_, camera_frame, ros::Time(0));
        T_bc_ = toEigen(t.transform);
        ROS_INFO_STREAM("slam_node: camera mount " << base_frame_ << " -> " << camera_frame << " from TF");
        return T_bc_;
      } catch (const tf2::TransformException& e) {
        if (first_extrinsic_wait_.isZero()) {
          first_extrinsic_wait_ = stamp;
        }
        const bool waited = (stamp - first_extrinsic_wait_).toSec() >= extrinsic_timeout_ ||
                            stamp < first_extrinsic_wait_;
        if (extrinsic_source_ == "tf" || !waited) {
          ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: waiting for TF " << base_frame_ << " -> " << camera_frame << " ("
                                                                     << e.what() << ")");
          return std::nullopt;
        }
      }
    }
    T_bc_ = param_mount_;
    ROS_WARN_STREAM("slam_node: camera mount " << base_frame_ << " -> " << camera_frame
                                               << " from parameters (camera_mount_xyz, camera_mount_rpy_deg)");
    return T_bc_;
  }

  void process(const Pair& pair) {
    const auto& image = pair.image;
    std::shared_ptr<wti::slam::PinholeCamera> camera;
    bool changed = false;
    {
      std::lock_guard<std::mutex> lock(camera_mutex_);
      camera = camera_;
      changed = camera_changed_;
      camera_changed_ = false;
    }
    bool restart = false;
    {
      std::lock_guard<std::mutex> lock(sync_mutex_);
      restart = restart_requested_;
      restart_requested_ = false;
    }
    std::lock_guard<std::mutex> lock(slam_mutex_);
    if (changed || restart || !slam_) {
      slam_ = std::make_unique<wti::slam::System>(*camera, config_);
      clearOutputsLocked();
    }
    const std::string camera_frame = camera_frame_param_.empty() ? stripSlash(image->header.frame_id) : camera_frame_param_;
    const auto T_bc = extrinsic(camera_frame, image->header.stamp);
    if (!T_bc) {
      ++frames_waiting_extrinsic_;
      return;
    }
    if (static_cast<int>(image->width) != camera->width() || static_cast<int>(image->height) != camera->height()) {
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: image " << image->width << "x" << image->height << " but camera_info "
                                                        << camera->width() << "x" << camera->height() << ": dropped");
      return;
    }
    cv_bridge::CvImageConstPtr grey;
    try {
      grey = cv_bridge::toCvShare(image, sensor_msgs::image_encodings::MONO8);
    } catch (const std::exception& e) {
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: image encoding " << image->encoding << ": " << e.what() << ": dropped");
      return;
    }
    cv::Mat depth;
    if (pair.depth) {
      depth = depthMetres(*pair.depth, grey->image.size());
    }
    wti::slam::TrackingResult r;
    try {
      r = slam_->track(grey->image, depth, image->header.stamp.toSec(), odometryCamera(image->header.stamp, *T_bc));
    } catch (const std::invalid_argument& e) {
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: frame refused by the core: " << e.what());
      return;
    }
    ++frames_tracked_;
    tracking_ms_sum_ += r.tracking_ms;
    if (r.reset) {
      clearOutputsLocked();
      ROS_WARN("slam_node: lost right after initialisation: the map was dropped, initialising again");
    }
    if (r.initialised) {
      ROS_INFO_STREAM("slam_node: initialised at " << image->header.stamp << " with " << r.depth_keypoints
                                                   << " keypoints with depth, " << r.map_points << " map points");
      levelMap();
    }
    if (r.relocalised) {
      ROS_INFO_STREAM("slam_node: relocalised at " << image->header.stamp);
    }
    if (r.state != state_.load()) {
      ROS_INFO_STREAM("slam_node: " << wti::slam::toString(state_.load()) << " -> " << wti::slam::toString(r.state));
    }
    state_ = r.state;
    publishState(r.state);
    if (r.pose_valid) {
      Eigen::Isometry3d T_up = Eigen::Isometry3d::Identity();
      T_up.linear() = R_level_;
      T_up.translation().z() = base_height_at_init_;
      const Eigen::Isometry3d T_map_base = T_up * *T_bc * r.T_world_camera * T_bc->inverse();
      T_map_world_ = T_up * *T_bc;
      publishPose(image->header.stamp, T_map_base);
    }
    last_result_ = r;
    last_grey_ = grey->image;
    last_stamp_ = image->header.stamp;
    last_camera_ = camera;
    publishDebugImage();
  }

  // The map's z must be up: with a camera fixed to the body (AR.Drone 2), a map begun in the air
  // (the SLAM initialises after takeoff) with the drone tilted into the wind (8 deg in 2.8 m/s)
  // would lean the plan's vertical rotor and every altitude by that much. The driver's odometry
  // (its IMU) knows the base's roll and pitch then; the map keeps the base's heading and position
  // at initialisation. No odometry: as before. A stabilised camera (the Bebop 2's horizon-level crop) is level already: its frame is the body's
  // heading frame, so the SLAM's map is too (levelling it by the body's tilt tilted it instead).
  void levelMap() {
    R_level_ = Eigen::Matrix3d::Identity();
    if (!level_with_odometry_ || odom_frame_.empty() || camera_stabilised_) {
      return;
    }
    geometry_msgs::TransformStamped odom;
    try {
      odom = tf_buffer_.lookupTransform(odom_frame_, base_frame_, ros::Time(0));
    } catch (const tf2::TransformException& e) {
      ROS_INFO_STREAM("slam_node: no " << odom_frame_ << " -> " << base_frame_
                                       << " at initialisation: the map's z is the base's then (" << e.what() << ")");
      return;
    }
    const Eigen::Matrix3d R = toEigen(odom.transform).linear();
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const Eigen::Matrix3d tilt = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
    if (!tilt.allFinite()) {
      return;
    }
    R_level_ = tilt;
    const double degrees = std::acos(std::clamp(tilt(2, 2), -1.0, 1.0)) * 180.0 / M_PI;
    ROS_INFO_STREAM("slam_node: the base was tilted " << degrees << " deg at initialisation (from "
                                                      << odom_frame_ << "): the map is levelled");
  }

  cv::Mat depthMetres(const sensor_msgs::Image& msg, const cv::Size& size) {
    if (static_cast<int>(msg.width) != size.width || static_cast<int>(msg.height) != size.height) {
      ++depth_size_mismatch_;
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: depth " << msg.width << "x" << msg.height << " but image " << size.width
                                                        << "x" << size.height << ": tracked without depth");
      return {};
    }
    try {
      const sensor_msgs::ImageConstPtr shared(new sensor_msgs::Image(msg));
      if (msg.encoding == sensor_msgs::image_encodings::TYPE_16UC1 || msg.encoding == sensor_msgs::image_encodings::MONO16) {
        cv::Mat metres;
        cv_bridge::toCvShare(shared)->image.convertTo(metres, CV_32F, 1e-3);
        return metres;  // 0 mm = no reading, which the core ignores
      }
      if (msg.encoding == sensor_msgs::image_encodings::TYPE_32FC1) {
        return cv_bridge::toCvCopy(shared)->image;
      }
      throw std::invalid_argument("encoding " + msg.encoding + " (expected 32FC1 metres or 16UC1 millimetres)");
    } catch (const std::exception& e) {
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: unusable depth image: " << e.what() << ": tracked without depth");
      return {};
    }
  }

  void clearOutputsLocked() {
    std::lock_guard<std::mutex> lock(output_mutex_);
    history_.clear();
    path_dirty_ = true;
  }

  // --- outputs -----------------------------------------------------------------------------------

  void publishState(TrackingState state) {
    std_msgs::String msg;
    msg.data = wti::slam::toString(state);
    state_pub_.publish(msg);
  }

  void publishPose(const ros::Time& stamp, const Eigen::Isometry3d& T_map_base) {
    geometry_msgs::PoseStamped pose;
    pose.header.stamp = stamp;
    pose.header.frame_id = map_frame_;
    fill(pose.pose, T_map_base);
    pose_pub_.publish(pose);
    {
      std::lock_guard<std::mutex> lock(output_mutex_);
      history_.push_back({stamp, T_map_base});
      while (history_.size() > 600 || (history_.size() > 2 && (stamp - history_.front().first).toSec() > 10.0)) {
        history_.pop_front();
      }
      path_dirty_ = true;
    }
    if (publish_tf_ && !publish_map_to_odom_) {
      geometry_msgs::TransformStamped t;
      t.header.stamp = stamp;
      t.header.frame_id = map_frame_;
      t.child_frame_id = base_frame_;
      fill(t.transform, T_map_base);
      tf_broadcaster_.sendTransform(t);
    }
  }

  // map -> odom = (map <- base)(t) (odom <- base)(t)^-1 at the newest odometry stamp t, with the SLAM's
  // pose interpolated there (the driver's odometry is slower than the camera: 5 Hz on the Bebop)
  void publishMapToOdom() {
    if (!publish_tf_) {
      return;
    }
    geometry_msgs::TransformStamped odom;
    try {
      odom = tf_buffer_.lookupTransform(odom_frame_, base_frame_, ros::Time(0));
    } catch (const tf2::TransformException& e) {
      ROS_WARN_STREAM_THROTTLE(10.0, "slam_node: no TF " << odom_frame_ << " -> " << base_frame_ << " from the driver ("
                                                         << e.what() << "): map -> " << odom_frame_ << " waits");
      return;
    }
    const ros::Time t = odom.header.stamp;
    if (t == last_odom_stamp_) {
      return;
    }
    std::optional<Eigen::Isometry3d> T_map_base;
    {
      std::lock_guard<std::mutex> lock(output_mutex_);
      for (size_t i = 1; i < history_.size(); ++i) {
        const auto& [t0, p0] = history_[i - 1];
        const auto& [t1, p1] = history_[i];
        if (t0 <= t && t <= t1 && (t1 - t0).toSec() <= 0.25) {
          const double s = (t1 - t0).toSec() > 0 ? (t - t0).toSec() / (t1 - t0).toSec() : 0.0;
          T_map_base = interpolate(p0, p1, s);
          break;
        }
      }
      if (!T_map_base && !history_.empty() && std::fabs((history_.back().first - t).toSec()) <= 0.02) {
        T_map_base = history_.back().second;
      }
    }
    if (!T_map_base) {
      return;  // no SLAM pose at the odometry's stamp (yet, or lost)
    }
    last_odom_stamp_ = t;
    geometry_msgs::TransformStamped out;
    out.header.stamp = t + ros::Duration(transform_tolerance_);
    out.header.frame_id = map_frame_;
    out.child_frame_id = odom_frame_;
    fill(out.transform, *T_map_base * toEigen(odom.transform).inverse());
    tf_broadcaster_.sendTransform(out);
  }

  void publishMapPointsAndPath() {
    const bool want_points = points_pub_.getNumSubscribers() > 0;
    bool want_path = false;
    {
      std::lock_guard<std::mutex> lock(output_mutex_);
      want_path = path_dirty_;
      path_dirty_ = false;
    }
    if (!want_points && !want_path) {
      return;
    }
    std::vector<Eigen::Vector3d> points;
    std::vector<wti::slam::StampedPose> trajectory;
    Eigen::Isometry3d T_map_world;
    Eigen::Isometry3d T_bc;
    ros::Time stamp;
    {
      std::lock_guard<std::mutex> lock(slam_mutex_);
      if (!slam_ || !T_bc_ || !T_map_world_) {
        return;
      }
      if (want_points) {
        points = slam_->mapPoints();
      }
      if (want_path) {
        trajectory = slam_->trajectory();
      }
      T_map_world = *T_map_world_;
      T_bc = *T_bc_;
      stamp = last_stamp_;
    }
    if (want_points) {
      sensor_msgs::PointCloud2 cloud;
      cloud.header.stamp = stamp;
      cloud.header.frame_id = map_frame_;
      sensor_msgs::PointCloud2Modifier modifier(cloud);
      modifier.setPointCloud2FieldsByString(1, "xyz");
      modifier.resize(points.size());
      sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
      for (const auto& p : points) {
        const Eigen::Vector3d q = T_map_world * p;
        *x = static_cast<float>(q.x());
        *y = static_cast<float>(q.y());
        *z = static_cast<float>(q.z());
        ++x;
        ++y;
        ++z;
      }
      points_pub_.publish(cloud);
    }
    if (want_path) {
      nav_msgs::Path path;
      path.header.stamp = stamp;
      path.header.frame_id = map_frame_;
      const size_t step = std::max<size_t>(1, trajectory.size() / std::max(1, max_path_poses_) + 1);
      for (size_t i = 0; i < trajectory.size(); i += step) {
        geometry_msgs::PoseStamped p;
        p.header.stamp = ros::Time(trajectory[i].timestamp);
        p.header.frame_id = map_frame_;
        fill(p.pose, T_map_world * trajectory[i].pose * T_bc.inverse());
        path.poses.push_back(p);
      }
      path_pub_.publish(path);
    }
  }

  // the map points seen from the current pose, drawn on the frame (slam_mutex_ held)
  void publishDebugImage() {
    if (debug_pub_.getNumSubscribers() == 0 || last_grey_.empty() || !last_camera_) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (debug_image_rate_ <= 0.0 ||
        std::chrono::duration<double>(now - last_debug_).count() < 1.0 / debug_image_rate_) {
      return;
    }
    last_debug_ = now;
    cv::Mat colour;
    cv::cvtColor(last_grey_, colour, cv::COLOR_GRAY2BGR);
    const auto& r = last_result_;
    int drawn = 0;
    if (r.pose_valid) {
      const Eigen::Isometry3d T_cw = r.T_world_camera.inverse();
      std::vector<cv::Point3f> in_front;
      for (const auto& p : slam_->mapPoints()) {
        const Eigen::Vector3d c = T_cw * p;
        if (c.z() > 0.1) {
          in_front.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
        }
      }
      if (!in_front.empty()) {
        std::vector<cv::Point2f> pixels;
        cv::projectPoints(in_front, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), last_camera_->K(), last_camera_->distortion(),
                          pixels);
        for (const auto& px : pixels) {
          if (px.x >= 0 && px.y >= 0 && px.x < colour.cols && px.y < colour.rows) {
            cv::circle(colour, px, 3, cv::Scalar(0, 220, 0), 1, cv::LINE_AA);
            ++drawn;
          }
        }
      }
    }
    std::ostringstream text;
    text << wti::slam::toString(r.state) << "  tracked " << r.tracked_points << "/" << r.keypoints << "  depth "
         << r.depth_keypoints << "  KF " << r.keyframes << "  MP " << r.map_points << "  in view " << drawn << "  "
         << std::fixed << std::setprecision(1) << r.tracking_ms << " ms";
    const cv::Scalar colour_text = r.state == TrackingState::OK ? cv::Scalar(0, 255, 0)
                                   : r.state == TrackingState::LOST ? cv::Scalar(0, 0, 255)
                                                                    : cv::Scalar(0, 200, 255);
    cv::putText(colour, text.str(), cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(colour, text.str(), cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour_text, 1, cv::LINE_AA);
    std_msgs::Header header;
    header.stamp = last_stamp_;
    header.frame_id = camera_frame_param_.empty() ? "" : camera_frame_param_;
    debug_pub_.publish(cv_bridge::CvImage(header, sensor_msgs::image_encodings::BGR8, colour).toImageMsg());
  }

  void heartbeat() {
    if (!cameraReady()) {
      ROS_WARN_STREAM_THROTTLE(5.0, "slam_node: waiting for camera_info on " << camera_info_topic_ << " ("
                                                                             << images_before_camera_info_.load()
                                                                             << " images so far not tracked)");
    } else if (!depth_topic_.empty() && needDepth() && images_received_ > 0 && depths_received_ == 0) {
      ROS_WARN_STREAM_THROTTLE(10.0, "slam_node: waiting for depth on " << depth_topic_);
    }
    publishState(state_.load());
  }

  // --- services ----------------------------------------------------------------------------------

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::lock_guard<std::mutex> lock(slam_mutex_);
    if (slam_) {
      slam_->reset();
    }
    clearOutputsLocked();
    state_ = TrackingState::NOT_INITIALISED;
    publishState(TrackingState::NOT_INITIALISED);
    res.success = true;
    res.message = "map dropped; the next frame with enough depth initialises a new one (map = base_link then)";
    ROS_WARN("slam_node: reset requested: %s", res.message.c_str());
    return true;
  }

  bool onSave(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    std::vector<wti::slam::StampedPose> trajectory;
    {
      std::lock_guard<std::mutex> lock(slam_mutex_);
      if (!slam_ || !T_bc_ || !T_map_world_) {
        res.success = false;
        res.message = "nothing tracked yet";
        return true;
      }
      trajectory = slam_->trajectory();
      for (auto& p : trajectory) {
        p.pose = *T_map_world_ * p.pose * T_bc_->inverse();
      }
    }
    const std::time_t now = std::time(nullptr);
    char name[64];
    std::strftime(name, sizeof(name), "slam_trajectory_%Y%m%d_%H%M%S.tum", std::localtime(&now));
    const std::string path = trajectory_folder_ + "/" + name;
    std::ofstream out(path);
    if (!out) {
      res.success = false;
      res.message = "cannot write " + path;
      return true;
    }
    wti::slam::writeTum(out, trajectory);
    res.success = static_cast<bool>(out);
    res.message = path;
    ROS_INFO_STREAM("slam_node: " << trajectory.size() << " poses of " << base_frame_ << " in " << map_frame_ << " -> "
                                  << path);
    return true;
  }

  ros::NodeHandle nh_, pnh_, cfg_;  // cfg_: ~slam_node (config/slam_node.yaml's section)
  // parameters
  std::string image_topic_, camera_info_topic_, depth_topic_, depth_mode_;
  std::string map_frame_, odom_frame_, base_frame_, camera_frame_param_;
  std::string extrinsic_source_, trajectory_folder_;
  bool odometry_motion_prior_ = true;
  bool odometry_announced_ = false;
  wti::slam::OdometryBuffer odometry_;
  bool publish_map_to_odom_ = false, publish_tf_ = true;
  double transform_tolerance_ = 0.1, odom_tf_rate_ = 20.0, sync_timeout_ = 0.5, map_points_rate_ = 1.0;
  Eigen::Matrix3d R_level_ = Eigen::Matrix3d::Identity();  // map <- base's heading frame at initialisation
  bool level_with_odometry_ = true, camera_stabilised_ = false;
  double debug_image_rate_ = 5.0, base_height_at_init_ = 0.0, extrinsic_timeout_ = 3.0, time_jump_reset_ = 1.0;
  int queue_size_ = 2, max_path_poses_ = 20000;
  Eigen::Isometry3d param_mount_ = Eigen::Isometry3d::Identity();
  wti::slam::SlamConfig config_;
  WaitForDepth wait_ = WaitForDepth::ALWAYS;

  ros::Publisher state_pub_, pose_pub_, path_pub_, points_pub_, debug_pub_, frame_pub_;
  ros::ServiceServer reset_srv_, save_srv_;
  ros::Subscriber info_sub_, image_sub_, depth_sub_;
  ros::WallTimer state_timer_, slow_timer_;
  ros::Timer odom_timer_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;

  // camera (callback thread writes, worker reads)
  std::mutex camera_mutex_;
  std::shared_ptr<wti::slam::PinholeCamera> camera_;
  bool camera_changed_ = false;

  // stamp matching (callback thread)
  std::mutex sync_mutex_;
  std::deque<sensor_msgs::ImageConstPtr> pending_;
  std::map<ros::Time, sensor_msgs::ImageConstPtr> depths_;
  ros::Time last_image_stamp_;
  bool restart_requested_ = false;

  // frames to track
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Pair> queue_;
  bool stopping_ = false;
  std::thread worker_;

  // the SLAM (worker thread; services and timers lock it)
  std::mutex slam_mutex_;
  std::unique_ptr<wti::slam::System> slam_;
  std::optional<Eigen::Isometry3d> T_bc_;
  std::optional<Eigen::Isometry3d> T_map_world_;
  ros::Time first_extrinsic_wait_;
  wti::slam::TrackingResult last_result_;
  cv::Mat last_grey_;
  ros::Time last_stamp_;
  std::shared_ptr<wti::slam::PinholeCamera> last_camera_;
  std::chrono::steady_clock::time_point last_debug_{};
  std::atomic<TrackingState> state_{TrackingState::NOT_INITIALISED};

  // outputs
  std::mutex output_mutex_;
  std::deque<std::pair<ros::Time, Eigen::Isometry3d>> history_;
  bool path_dirty_ = false;
  ros::Time last_odom_stamp_;

  // counters
  std::atomic<long> images_received_{0}, depths_received_{0}, images_before_camera_info_{0};
  long out_of_order_ = 0, no_depth_ = 0, dropped_busy_ = 0, depth_size_mismatch_ = 0, frames_waiting_extrinsic_ = 0;
  long frames_tracked_ = 0;
  double tracking_ms_sum_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "slam_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::unique_ptr<SlamNode> node;
  try {
    node = std::make_unique<SlamNode>(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("slam_node: " << e.what());
    return 2;
  }
  ros::AsyncSpinner spinner(2);  // image and depth callbacks beside the timers and services
  spinner.start();
  ros::waitForShutdown();
  node.reset();
  return 0;
}
