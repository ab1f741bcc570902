// slam_offline: feeds a bag through the SLAM core as fast as it can and writes the trajectory
// (TUM) and a JSON of per-frame timing and state. Not part of the core: it reads bags with the
// rosbag C++ API and converts images with cv_bridge.
//
//   rosrun wind_turbine_inspection slam_offline --bag X.bag [--image-topic T] [--camera-info-topic T]
//       [--depth-topic T | --depth constant|init_only|none --distance D] [--config slam.yaml]
//       [--extrinsic-from-tf [--body-frame base_link]] [--odometry-topic T] [--threaded]
//       [--max-frames N] --out-trajectory traj.tum --out-json result.json
#include <cv_bridge/cv_bridge.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_msgs/TFMessage.h>

#include <sys/resource.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "wind_turbine_inspection/slam/camera_rig.h"
#include "wind_turbine_inspection/slam/odometry_buffer.h"
#include "wind_turbine_inspection/slam/pinhole_camera.h"
#include "wind_turbine_inspection/slam/slam_config.h"
#include "wind_turbine_inspection/slam/system.h"

namespace {

using wti::slam::TrackingState;

struct Options {
  std::string bag;
  std::string image_topic;
  std::string camera_info_topic;
  std::string depth_topic;
  std::string depth_mode = "none";  // topic | constant | init_only | none
  double distance = 0.0;
  std::string config;
  std::string out_trajectory;
  std::string out_json;
  bool extrinsic_from_tf = false;
  std::string body_frame = "base_link";
  std::string odometry_topic;  // nav_msgs/Odometry of the body: the tracker's motion prior
  bool camera_stabilised = false;  // the camera stays level (the Bebop 2's crop): odometry levelled
  bool threaded = false;
  long max_frames = 0;
  double start = 0.0;       // s after the first image: skip the images before
  double duration = 0.0;    // s of images to process, 0 = all
  double blackout_start = -1.0;  // s after the first processed image: frames made black ...
  double blackout_duration = 0.0;  // ... for this long (a recovery test)
};

const char* kUsage =
    "usage: slam_offline --bag X.bag [--image-topic T] [--camera-info-topic T]\n"
    "         [--depth-topic T | --depth constant|init_only|none --distance D] [--config slam.yaml]\n"
    "         [--extrinsic-from-tf [--body-frame base_link]] [--odometry-topic T [--camera-stabilised]]\n"
    "         [--threaded]\n"
    "         [--max-frames N]\n"
    "         [--start S] [--duration S] [--blackout START:DURATION]\n"
    "         --out-trajectory traj.tum --out-json result.json\n"
    "  --image-topic        sensor_msgs/Image (rgb8, bgr8, mono8); default: the bag's only */image_raw\n"
    "  --camera-info-topic  default: camera_info beside the image topic\n"
    "  --depth-topic        32FC1 (m) or 16UC1 (mm) depth, matched to images by exact stamp\n"
    "  --depth MODE         synthetic depth: constant (every pixel = D on every frame) or init_only\n"
    "                       (the same images, but the SLAM ignores depth once initialised)\n"
    "  --extrinsic-from-tf  write the body frame's trajectory, with the body -> camera transform from\n"
    "                       /tf_static (the map frame is then the body at initialisation)\n"
    "  --odometry-topic     the driver's nav_msgs/Odometry (odom -> body): each frame gets the camera's\n"
    "                       pose in it as read so far (the node's view), body -> camera from /tf_static\n"
    "  --camera-stabilised  the camera stays level whatever the body's tilt (the Bebop 2): the\n"
    "                       odometry's roll and pitch are left out of the camera's pose\n"
    "  --threaded           local mapping in its own thread (default: synchronous, deterministic)\n"
    "  --start, --duration  seconds after the bag's first image to start, and how long to run\n"
    "  --blackout A:B       images from A s after the first processed one, for B s, are made black\n";

[[noreturn]] void usageError(const std::string& message) {
  std::cerr << "slam_offline: " << message << "\n" << kUsage;
  std::exit(2);
}

Options parseOptions(int argc, char** argv) {
  Options o;
  bool depth_mode_given = false;
  bool distance_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        usageError(arg + " needs a value");
      }
      return argv[++i];
    };
    if (arg == "--bag") {
      o.bag = value();
    } else if (arg == "--image-topic") {
      o.image_topic = value();
    } else if (arg == "--camera-info-topic") {
      o.camera_info_topic = value();
    } else if (arg == "--depth-topic") {
      o.depth_topic = value();
    } else if (arg == "--depth") {
      o.depth_mode = value();
      depth_mode_given = true;
    } else if (arg == "--distance") {
      const std::string v = value();
      char* end = nullptr;
      o.distance = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(o.distance > 0.0) || !std::isfinite(o.distance)) {
        usageError("--distance must be a positive number of metres, got " + v);
      }
      distance_given = true;
    } else if (arg == "--config") {
      o.config = value();
    } else if (arg == "--out-trajectory") {
      o.out_trajectory = value();
    } else if (arg == "--out-json") {
      o.out_json = value();
    } else if (arg == "--extrinsic-from-tf") {
      o.extrinsic_from_tf = true;
    } else if (arg == "--body-frame") {
      o.body_frame = value();
    } else if (arg == "--odometry-topic") {
      o.odometry_topic = value();
    } else if (arg == "--camera-stabilised") {
      o.camera_stabilised = true;
    } else if (arg == "--threaded") {
      o.threaded = true;
    } else if (arg == "--max-frames") {
      o.max_frames = std::strtol(value().c_str(), nullptr, 10);
    } else if (arg == "--start" || arg == "--duration") {
      const std::string v = value();
      char* end = nullptr;
      const double seconds = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(seconds >= 0.0)) {
        usageError(arg + " takes a number of seconds >= 0, got " + v);
      }
      (arg == "--start" ? o.start : o.duration) = seconds;
    } else if (arg == "--blackout") {
      const std::string v = value();
      const auto colon = v.find(':');
      char* end1 = nullptr;
      char* end2 = nullptr;
      if (colon != std::string::npos) {
        o.blackout_start = std::strtod(v.substr(0, colon).c_str(), &end1);
        o.blackout_duration = std::strtod(v.substr(colon + 1).c_str(), &end2);
      }
      if (colon == std::string::npos || *end1 != '\0' || *end2 != '\0' || !(o.blackout_start >= 0.0) ||
          !(o.blackout_duration > 0.0)) {
        usageError("--blackout takes START:DURATION in seconds, got " + v);
      }
    } else if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      usageError("unknown argument " + arg);
    }
  }
  if (o.bag.empty()) {
    usageError("--bag is required");
  }
  if (o.out_trajectory.empty() || o.out_json.empty()) {
    usageError("--out-trajectory and --out-json are required");
  }
  if (!o.depth_topic.empty()) {
    if (depth_mode_given) {
      usageError("give either --depth-topic or --depth MODE, not both");
    }
    o.depth_mode = "topic";
  } else if (o.depth_mode == "constant" || o.depth_mode == "init_only") {
    if (!distance_given) {
      usageError("--depth " + o.depth_mode + " needs --distance D");
    }
  } else if (o.depth_mode != "none") {
    usageError("--depth must be constant, init_only or none, got " + o.depth_mode);
  }
  return o;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) {
    return "null";
  }
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

struct FrameRecord {
  double stamp;
  TrackingState state;
  double features_ms;
  double tracking_ms;
  double mapping_ms;
  int keypoints;
  int depth_keypoints;
  int tracked;
  bool keyframe;
  bool had_depth;
  bool black;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) {
    return std::nan("");
  }
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

double mean(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

std::string statsJson(const std::vector<double>& v) {
  return "{\"mean\": " + jsonNumber(mean(v)) + ", \"median\": " + jsonNumber(quantile(v, 0.5)) +
         ", \"p95\": " + jsonNumber(quantile(v, 0.95)) +
         ", \"max\": " + jsonNumber(v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end())) + "}";
}

Eigen::Isometry3d toEigen(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return T;
}

// T_parent_child chains from /tf_static: the transform body -> camera (T_body_camera).
std::optional<Eigen::Isometry3d> lookupStatic(const std::map<std::string, std::pair<std::string, Eigen::Isometry3d>>& tree,
                                              const std::string& body, const std::string& camera) {
  Eigen::Isometry3d T_ancestor_camera = Eigen::Isometry3d::Identity();
  std::string frame = camera;
  for (int hops = 0; hops < 64; ++hops) {
    if (frame == body) {
      return T_ancestor_camera;
    }
    const auto it = tree.find(frame);
    if (it == tree.end()) {
      return std::nullopt;
    }
    T_ancestor_camera = it->second.second * T_ancestor_camera;
    frame = it->second.first;
  }
  return std::nullopt;
}

std::string stripSlash(const std::string& s) { return !s.empty() && s[0] == '/' ? s.substr(1) : s; }

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parseOptions(argc, argv);
  wti::slam::SlamConfig config;
  try {
    if (!opt.config.empty()) {
      config = wti::slam::loadSlamConfig(opt.config);
    }
  } catch (const std::exception& e) {
    std::cerr << "slam_offline: " << e.what() << "\n";
    return 2;
  }
  if (opt.depth_mode == "constant") {
    config.depth.use_depth_after_init = true;
  } else if (opt.depth_mode == "init_only") {
    config.depth.use_depth_after_init = false;
  }
  if (opt.threaded) {
    config.mapping.threaded = true;
  }

  rosbag::Bag bag;
  try {
    bag.open(opt.bag, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    std::cerr << "slam_offline: cannot open " << opt.bag << ": " << e.what() << "\n";
    return 2;
  }
  // topics: the given ones, or the simulator's layout (*/image_raw with camera_info beside it)
  std::string image_topic = opt.image_topic;
  {
    rosbag::View all(bag);
    std::vector<std::string> images;
    for (const auto* c : all.getConnections()) {
      if (c->datatype == "sensor_msgs/Image" && c->topic.size() >= 9 &&
          c->topic.compare(c->topic.size() - 9, 9, "image_raw") == 0 &&
          std::find(images.begin(), images.end(), c->topic) == images.end()) {
        images.push_back(c->topic);
      }
    }
    if (image_topic.empty()) {
      if (images.size() != 1) {
        std::cerr << "slam_offline: the bag has " << images.size() << " */image_raw topics; give --image-topic\n";
        return 2;
      }
      image_topic = images.front();
    }
  }
  std::string info_topic = opt.camera_info_topic;
  if (info_topic.empty()) {
    info_topic = image_topic.substr(0, image_topic.rfind('/') + 1) + "camera_info";
  }
  std::vector<std::string> topics = {image_topic, info_topic};
  if (!opt.depth_topic.empty()) {
    topics.push_back(opt.depth_topic);
  }
  if (opt.extrinsic_from_tf || !opt.odometry_topic.empty()) {
    topics.push_back("/tf_static");
  }
  if (!opt.odometry_topic.empty()) {
    topics.push_back(opt.odometry_topic);
  }
  wti::slam::OdometryBuffer odometry;
  std::string odometry_body_frame;
  std::optional<Eigen::Isometry3d> odometry_T_body_camera;  // from /tf_static, once found
  long odometry_frames = 0;

  std::unique_ptr<wti::slam::System> slam;
  std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> static_tree;  // child -> (parent, T_parent_child)
  std::string camera_frame;
  std::deque<sensor_msgs::Image::ConstPtr> pending;
  std::map<ros::Time, sensor_msgs::Image::ConstPtr> depths;
  ros::Time latest_depth_stamp(0, 0);
  cv::Mat constant_depth;
  std::vector<FrameRecord> records;
  std::vector<wti::slam::StampedPose> trajectory;
  long skipped_before_camera_info = 0;
  long depth_size_mismatch = 0;
  long failed_frames = 0;
  std::string last_error;
  bool stop = false;

  std::optional<double> first_image_stamp;
  std::optional<double> first_processed_stamp;
  long blacked_out = 0;
  auto process = [&](const sensor_msgs::Image::ConstPtr& image, const sensor_msgs::Image::ConstPtr& depth_msg) {
    if (stop) {
      return;
    }
    const double stamp = image->header.stamp.toSec();
    if (!first_image_stamp) {
      first_image_stamp = stamp;
    }
    if (stamp < *first_image_stamp + opt.start - 1e-6) {
      return;
    }
    if (opt.duration > 0.0 && stamp > *first_image_stamp + opt.start + opt.duration + 1e-6) {
      stop = true;
      return;
    }
    if (!first_processed_stamp) {
      first_processed_stamp = stamp;
    }
    cv_bridge::CvImageConstPtr gray;
    try {
      gray = cv_bridge::toCvShare(image, sensor_msgs::image_encodings::MONO8);
    } catch (const std::exception& e) {
      ++failed_frames;
      last_error = std::string("image conversion: ") + e.what();
      return;
    }
    cv::Mat grey_image = gray->image;
    const double since = stamp - *first_processed_stamp;
    const bool black = opt.blackout_start >= 0.0 && since >= opt.blackout_start - 1e-6 &&
                       since < opt.blackout_start + opt.blackout_duration - 1e-6;
    if (black) {
      grey_image = cv::Mat::zeros(gray->image.size(), CV_8UC1);
      ++blacked_out;
    }
    cv::Mat depth;
    if (depth_msg) {
      try {
        if (depth_msg->encoding == sensor_msgs::image_encodings::TYPE_16UC1) {
          cv_bridge::toCvShare(depth_msg)->image.convertTo(depth, CV_32F, 1e-3);
        } else {
          depth = cv_bridge::toCvShare(depth_msg, sensor_msgs::image_encodings::TYPE_32FC1)->image;
        }
      } catch (const std::exception& e) {
        last_error = std::string("depth conversion: ") + e.what();
        depth = cv::Mat();
      }
      if (!depth.empty() && depth.size() != gray->image.size()) {
        ++depth_size_mismatch;
        depth = cv::Mat();
      }
    } else if (opt.depth_mode == "constant" || opt.depth_mode == "init_only") {
      if (constant_depth.size() != gray->image.size()) {
        constant_depth = cv::Mat(gray->image.size(), CV_32FC1, cv::Scalar(opt.distance));
      }
      depth = constant_depth;
    }
    std::optional<Eigen::Isometry3d> T_odom_camera;
    if (!odometry_body_frame.empty()) {
      if (!odometry_T_body_camera) {
        odometry_T_body_camera = lookupStatic(static_tree, odometry_body_frame, camera_frame);
      }
      const auto T_odom_body = odometry.poseAt(stamp);
      if (T_odom_body && odometry_T_body_camera) {
        T_odom_camera =
            (opt.camera_stabilised ? wti::slam::levelled(*T_odom_body) : *T_odom_body) * *odometry_T_body_camera;
        ++odometry_frames;
      }
    }
    wti::slam::TrackingResult r;
    try {
      r = slam->track(grey_image, depth, stamp, T_odom_camera);
    } catch (const std::invalid_argument& e) {
      ++failed_frames;
      last_error = e.what();
      return;
    }
    records.push_back({stamp, r.state, r.features_ms, r.tracking_ms, r.mapping_ms, r.keypoints, r.depth_keypoints,
                       r.tracked_points, r.keyframe_inserted, !depth.empty(), black});
    if (opt.max_frames > 0 && static_cast<long>(records.size()) >= opt.max_frames) {
      stop = true;
    }
  };
  // images wait until their depth (same stamp) arrives, or until it cannot come any more
  auto flush = [&](const ros::Time& now, bool final) {
    while (!pending.empty()) {
      const auto image = pending.front();
      const ros::Time stamp = image->header.stamp;
      if (opt.depth_mode != "topic") {
        process(image, nullptr);
      } else if (const auto it = depths.find(stamp); it != depths.end()) {
        process(image, it->second);
      } else if (final || latest_depth_stamp > stamp || now > stamp + ros::Duration(1.0)) {
        process(image, nullptr);
      } else {
        break;
      }
      pending.pop_front();
      while (!depths.empty() && depths.begin()->first <= stamp) {
        depths.erase(depths.begin());
      }
    }
  };

  const auto wall_start = std::chrono::steady_clock::now();
  try {
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : view) {
      if (stop) {
        break;
      }
      const std::string& topic = m.getTopic();
      if (topic == "/tf_static") {
        if (const auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
          for (const auto& t : tf->transforms) {
            static_tree[stripSlash(t.child_frame_id)] = {stripSlash(t.header.frame_id), toEigen(t.transform)};
          }
        }
      } else if (topic == info_topic) {
        if (slam) {
          continue;
        }
        const auto info = m.instantiate<sensor_msgs::CameraInfo>();
        if (!info) {
          continue;
        }
        std::vector<double> distortion(info->D.begin(), info->D.end());
        try {
          const wti::slam::PinholeCamera camera(static_cast<int>(info->width), static_cast<int>(info->height), info->K[0],
                                                info->K[4], info->K[2], info->K[5], distortion);
          slam = std::make_unique<wti::slam::System>(camera, config);
        } catch (const std::exception& e) {
          std::cerr << "slam_offline: unusable camera_info on " << info_topic << ": " << e.what() << "\n";
          return 1;
        }
      } else if (topic == image_topic) {
        const auto image = m.instantiate<sensor_msgs::Image>();
        if (!image) {
          continue;
        }
        if (!slam) {
          ++skipped_before_camera_info;
          continue;
        }
        if (camera_frame.empty()) {
          camera_frame = stripSlash(image->header.frame_id);
        }
        pending.push_back(image);
        flush(m.getTime(), false);
      } else if (topic == opt.odometry_topic) {
        if (const auto odom = m.instantiate<nav_msgs::Odometry>()) {
          const auto& p = odom->pose.pose;
          Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
          T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
          T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)
                           .normalized()
                           .toRotationMatrix();
          if (odometry.add(odom->header.stamp.toSec(), T)) {
            odometry_body_frame = stripSlash(odom->child_frame_id);
          }
        }
      } else if (topic == opt.depth_topic) {
        const auto depth = m.instantiate<sensor_msgs::Image>();
        if (!depth) {
          continue;
        }
        depths[depth->header.stamp] = depth;
        latest_depth_stamp = std::max(latest_depth_stamp, depth->header.stamp);
        flush(m.getTime(), false);
      }
    }
    flush(ros::TIME_MAX, true);
  } catch (const std::exception& e) {
    std::cerr << "slam_offline: reading " << opt.bag << ": " << e.what() << "\n";
    return 1;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!opt.odometry_topic.empty() && odometry_frames == 0) {
    std::cerr << "slam_offline: warning: no frame had odometry from " << opt.odometry_topic
              << (odometry_body_frame.empty() ? " (no nav_msgs/Odometry there)" : " (no /tf_static chain to the camera)")
              << ": tracked with the constant-velocity model\n";
  }
  if (!slam) {
    std::cerr << "slam_offline: no camera_info on " << info_topic << " in " << opt.bag << "\n";
    return 1;
  }

  // trajectory, camera or body frame
  std::optional<Eigen::Isometry3d> T_body_camera;
  if (opt.extrinsic_from_tf) {
    T_body_camera = lookupStatic(static_tree, opt.body_frame, camera_frame);
    if (!T_body_camera) {
      std::cerr << "slam_offline: no /tf_static chain " << opt.body_frame << " -> " << camera_frame << " in the bag\n";
      return 1;
    }
  }
  trajectory = slam->trajectory();
  if (T_body_camera) {
    for (auto& p : trajectory) {
      p.pose = *T_body_camera * p.pose * T_body_camera->inverse();
    }
  }
  {
    std::ofstream out(opt.out_trajectory);
    if (!out) {
      std::cerr << "slam_offline: cannot write " << opt.out_trajectory << "\n";
      return 1;
    }
    wti::slam::writeTum(out, trajectory);
  }

  long lost = 0, ok = 0, not_initialised = 0, keyframes_inserted = 0;
  std::vector<double> tracking, mapping, total, features;
  for (const auto& r : records) {
    lost += r.state == TrackingState::LOST ? 1 : 0;
    ok += r.state == TrackingState::OK ? 1 : 0;
    not_initialised += r.state == TrackingState::NOT_INITIALISED ? 1 : 0;
    keyframes_inserted += r.keyframe ? 1 : 0;
    tracking.push_back(r.tracking_ms);
    mapping.push_back(r.mapping_ms);
    features.push_back(r.features_ms);
    total.push_back(r.tracking_ms + r.mapping_ms);
  }
  // recovery after a blackout: the first frame after it that is tracked again
  std::optional<double> recovered_after_s;
  long lost_outside_blackout = 0;
  {
    std::optional<double> blackout_end;
    for (const auto& r : records) {
      if (r.black) {
        blackout_end = r.stamp;
      } else if (r.state == TrackingState::LOST) {
        ++lost_outside_blackout;
      }
      if (blackout_end && !r.black && !recovered_after_s && r.state == TrackingState::OK) {
        recovered_after_s = r.stamp - *blackout_end;
      }
    }
  }
  const double span = records.size() > 1 ? records.back().stamp - records.front().stamp : 0.0;
  const double camera_rate = span > 0.0 ? static_cast<double>(records.size() - 1) / span : std::nan("");
  std::ofstream json(opt.out_json);
  if (!json) {
    std::cerr << "slam_offline: cannot write " << opt.out_json << "\n";
    return 1;
  }
  json << "{\n";
  json << "  \"bag\": " << jsonString(opt.bag) << ",\n";
  json << "  \"image_topic\": " << jsonString(image_topic) << ",\n";
  json << "  \"camera_info_topic\": " << jsonString(info_topic) << ",\n";
  json << "  \"depth_mode\": " << jsonString(opt.depth_mode) << ",\n";
  json << "  \"depth_topic\": " << (opt.depth_topic.empty() ? "null" : jsonString(opt.depth_topic)) << ",\n";
  json << "  \"distance_m\": " << (opt.distance > 0.0 ? jsonNumber(opt.distance) : "null") << ",\n";
  json << "  \"config\": " << (opt.config.empty() ? "null" : jsonString(opt.config)) << ",\n";
  json << "  \"use_depth_after_init\": " << (config.depth.use_depth_after_init ? "true" : "false") << ",\n";
  json << "  \"mapping\": " << jsonString(config.mapping.threaded ? "threaded" : "synchronous") << ",\n";
  json << "  \"trajectory_frame\": " << jsonString(T_body_camera ? opt.body_frame : camera_frame) << ",\n";
  json << "  \"image_width\": " << slam->rig().camera.width() << ",\n";
  json << "  \"image_height\": " << slam->rig().camera.height() << ",\n";
  json << "  \"frames\": " << records.size() << ",\n";
  json << "  \"frames_ok\": " << ok << ",\n";
  json << "  \"lost_frames\": " << lost << ",\n";
  json << "  \"frames_not_initialised\": " << not_initialised << ",\n";
  json << "  \"frames_failed\": " << failed_frames << ",\n";
  json << "  \"skipped_before_camera_info\": " << skipped_before_camera_info << ",\n";
  json << "  \"depth_size_mismatch\": " << depth_size_mismatch << ",\n";
  json << "  \"last_error\": " << (last_error.empty() ? "null" : jsonString(last_error)) << ",\n";
  json << "  \"resets\": " << slam->resets() << ",\n";
  json << "  \"start_s\": " << jsonNumber(opt.start) << ",\n";
  json << "  \"blackout_frames\": " << blacked_out << ",\n";
  json << "  \"odometry_frames\": " << odometry_frames << ",\n";
  json << "  \"lost_frames_outside_blackout\": " << lost_outside_blackout << ",\n";
  json << "  \"recovered_after_blackout_s\": " << (recovered_after_s ? jsonNumber(*recovered_after_s) : "null") << ",\n";
  json << "  \"trajectory_poses\": " << trajectory.size() << ",\n";
  json << "  \"keyframes_inserted\": " << keyframes_inserted << ",\n";
  json << "  \"keyframes\": " << slam->keyFrameCount() << ",\n";
  json << "  \"map_points\": " << slam->mapPoints().size() << ",\n";
  {
    const auto m = slam->mappingStats();
    json << "  \"mapper\": {\"keyframes_processed\": " << m.keyframes_processed << ", \"points_created\": " << m.points_created
         << ", \"points_culled\": " << m.points_culled << ", \"points_fused\": " << m.points_fused
         << ", \"keyframes_culled\": " << m.keyframes_culled << ", \"bundle_adjustments\": " << m.bundle_adjustments
         << ", \"ms_insertion\": " << jsonNumber(m.ms_insertion) << ", \"ms_triangulation\": " << jsonNumber(m.ms_triangulation)
         << ", \"ms_fusion\": " << jsonNumber(m.ms_fusion) << ", \"ms_bundle_adjustment\": " << jsonNumber(m.ms_bundle_adjustment)
         << ", \"ms_keyframe_culling\": " << jsonNumber(m.ms_keyframe_culling) << "},\n";
  }
  json << "  \"features_ms\": " << statsJson(features) << ",\n";
  json << "  \"tracking_ms\": " << statsJson(tracking) << ",\n";
  json << "  \"mapping_ms\": " << statsJson(mapping) << ",\n";
  json << "  \"total_ms\": " << statsJson(total) << ",\n";
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  json << "  \"max_rss_mb\": " << jsonNumber(static_cast<double>(usage.ru_maxrss) / 1024.0) << ",\n";
  json << "  \"wall_s\": " << jsonNumber(wall_s) << ",\n";
  json << "  \"sequence_s\": " << jsonNumber(span) << ",\n";
  json << "  \"camera_rate_hz\": " << jsonNumber(camera_rate) << ",\n";
  json << "  \"realtime_factor\": " << jsonNumber(wall_s > 0.0 ? span / wall_s : std::nan("")) << ",\n";
  json << "  \"per_frame\": [\n";
  for (size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    json << "    {\"stamp\": " << std::fixed << std::setprecision(9) << r.stamp << std::defaultfloat
         << ", \"state\": " << jsonString(wti::slam::toString(r.state)) << ", \"features_ms\": " << jsonNumber(r.features_ms)
         << ", \"tracking_ms\": " << jsonNumber(r.tracking_ms) << ", \"mapping_ms\": " << jsonNumber(r.mapping_ms)
         << ", \"keypoints\": " << r.keypoints << ", \"depth_keypoints\": " << r.depth_keypoints
         << ", \"tracked\": " << r.tracked << ", \"keyframe\": " << (r.keyframe ? "true" : "false")
         << ", \"depth\": " << (r.had_depth ? "true" : "false") << ", \"black\": " << (r.black ? "true" : "false") << "}"
         << (i + 1 < records.size() ? "," : "") << "\n";
  }
  json << "  ]\n}\n";
  std::cout << "slam_offline: " << records.size() << " frames (" << ok << " OK, " << lost << " lost, " << not_initialised
            << " not initialised), " << slam->keyFrameCount() << " keyframes, tracking " << std::setprecision(3)
            << mean(tracking) << " ms/frame mean, mapping " << mean(mapping) << " ms/frame mean, " << wall_s
            << " s wall for " << span << " s of camera (" << (wall_s > 0 ? span / wall_s : 0.0) << "x real time)\n";
  return 0;
}
