#include "wind_turbine_inspection/slam/slam_config.h"

#include <opencv2/core.hpp>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace wti::slam {

namespace {

using FieldPtr = std::variant<int*, double*, bool*>;
struct Field {
  const char* key;
  FieldPtr ptr;
};
struct Section {
  const char* name;
  std::vector<Field> fields;
};

std::vector<Section> sectionsOf(SlamConfig& c) {
  return {
      {"orb",
       {{"n_features", &c.orb.n_features},
        {"scale_factor", &c.orb.scale_factor},
        {"n_levels", &c.orb.n_levels},
        {"ini_th_fast", &c.orb.ini_th_fast},
        {"min_th_fast", &c.orb.min_th_fast},
        {"use_quadtree", &c.orb.use_quadtree},
        {"grid_features_per_cell", &c.orb.grid_features_per_cell}}},
      {"depth",
       {{"bf", &c.depth.bf},
        {"th_depth", &c.depth.th_depth},
        {"min_depth", &c.depth.min_depth},
        {"max_depth", &c.depth.max_depth},
        {"max_depth_variation", &c.depth.max_depth_variation},
        {"use_depth_after_init", &c.depth.use_depth_after_init},
        {"min_init_points", &c.depth.min_init_points}}},
      {"tracking",
       {{"max_frames_between_keyframes", &c.tracking.max_frames_between_keyframes},
        {"min_frames_between_keyframes", &c.tracking.min_frames_between_keyframes},
        {"ref_ratio_depth", &c.tracking.ref_ratio_depth},
        {"ref_ratio_mono", &c.tracking.ref_ratio_mono},
        {"close_tracked_min", &c.tracking.close_tracked_min},
        {"close_untracked_min", &c.tracking.close_untracked_min},
        {"motion_model_radius", &c.tracking.motion_model_radius},
        {"local_map_radius", &c.tracking.local_map_radius},
        {"min_motion_matches", &c.tracking.min_motion_matches},
        {"min_reference_matches", &c.tracking.min_reference_matches},
        {"min_pose_inliers", &c.tracking.min_pose_inliers},
        {"min_local_map_inliers", &c.tracking.min_local_map_inliers},
        {"min_inliers_after_relocalisation", &c.tracking.min_inliers_after_relocalisation},
        {"local_map_max_keyframes", &c.tracking.local_map_max_keyframes},
        {"local_map_neighbours", &c.tracking.local_map_neighbours},
        {"reset_if_lost_with_keyframes", &c.tracking.reset_if_lost_with_keyframes},
        {"max_new_close_points", &c.tracking.max_new_close_points}}},
      {"mapping",
       {{"threaded", &c.mapping.threaded},
        {"triangulation_neighbours", &c.mapping.triangulation_neighbours},
        {"fusion_neighbours", &c.mapping.fusion_neighbours},
        {"ba_iterations_robust", &c.mapping.ba_iterations_robust},
        {"ba_iterations_refine", &c.mapping.ba_iterations_refine},
        {"ba_max_local_keyframes", &c.mapping.ba_max_local_keyframes},
        {"cull_keyframes", &c.mapping.cull_keyframes},
        {"redundant_ratio", &c.mapping.redundant_ratio},
        {"min_found_ratio", &c.mapping.min_found_ratio},
        {"min_covisibility_weight", &c.mapping.min_covisibility_weight}}},
      {"relocalisation",
       {{"candidates", &c.relocalisation.candidates},
        {"min_matches", &c.relocalisation.min_matches},
        {"ransac_reprojection_px", &c.relocalisation.ransac_reprojection_px},
        {"ransac_iterations", &c.relocalisation.ransac_iterations},
        {"min_ransac_inliers", &c.relocalisation.min_ransac_inliers}}},
      {"optimizer",
       {{"pose_rounds", &c.optimizer.pose_rounds},
        {"pose_iterations", &c.optimizer.pose_iterations},
        {"chi2_mono", &c.optimizer.chi2_mono},
        {"chi2_stereo", &c.optimizer.chi2_stereo}}},
      {"odometry",
       {{"motion_model", &c.odometry.motion_model},
        {"prior", &c.odometry.prior},
        {"prior_sigma_m", &c.odometry.prior_sigma_m},
        {"prior_sigma_fraction", &c.odometry.prior_sigma_fraction},
        {"max_gap_s", &c.odometry.max_gap_s},
        {"prior_huber", &c.odometry.prior_huber},
        {"height_prior", &c.odometry.height_prior},
        {"height_sigma_m", &c.odometry.height_sigma_m},
        {"height_offset_time_s", &c.odometry.height_offset_time_s}}},
  };
}

std::string allowedKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) {
    out += (out.empty() ? "" : ", ") + k;
  }
  return out;
}

void readField(const cv::FileNode& node, const Field& field, const std::string& where) {
  if (auto* i = std::get_if<int*>(&field.ptr)) {
    if (!node.isInt()) {
      throw std::runtime_error(where + ": expected an integer");
    }
    **i = static_cast<int>(node);
  } else if (auto* d = std::get_if<double*>(&field.ptr)) {
    if (!node.isInt() && !node.isReal()) {
      throw std::runtime_error(where + ": expected a number");
    }
    **d = static_cast<double>(node);
  } else if (auto* b = std::get_if<bool*>(&field.ptr)) {
    // cv::FileStorage reads YAML booleans as strings
    const std::string text = node.isString() ? static_cast<std::string>(node) : std::string();
    if (text == "true" || text == "True") {
      **b = true;
    } else if (text == "false" || text == "False") {
      **b = false;
    } else {
      throw std::runtime_error(where + ": expected true or false");
    }
  }
}

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument(key + ": " + what);
  }
}

// cv::FileStorage's YAML reader stumbles over comments after a value that contain a colon; plain
// YAML allows them, so they are removed first (a '#' at a line's start or after a blank, outside
// quotes).
std::string stripComments(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    char quote = 0;
    size_t cut = line.size();
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quote != 0) {
        quote = c == quote ? 0 : quote;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
        cut = i;
        break;
      }
    }
    std::string kept = line.substr(0, cut);
    while (!kept.empty() && (kept.back() == ' ' || kept.back() == '\t' || kept.back() == '\r')) {
      kept.pop_back();
    }
    if (!kept.empty()) {
      out += kept + "\n";
    }
  }
  return out;
}

}  // namespace

void validate(const SlamConfig& c) {
  require(c.orb.n_features >= 50, "orb.n_features", "must be >= 50");
  require(c.orb.scale_factor > 1.0 && c.orb.scale_factor <= 2.0, "orb.scale_factor", "must be in (1, 2]");
  require(c.orb.n_levels >= 1 && c.orb.n_levels <= 12, "orb.n_levels", "must be in 1..12");
  require(c.orb.ini_th_fast >= 1 && c.orb.ini_th_fast <= 255, "orb.ini_th_fast", "must be in 1..255");
  require(c.orb.min_th_fast >= 1 && c.orb.min_th_fast <= c.orb.ini_th_fast, "orb.min_th_fast",
          "must be in 1..ini_th_fast");
  require(c.orb.grid_features_per_cell >= 1.0, "orb.grid_features_per_cell", "must be >= 1");
  require(c.depth.bf > 0.0, "depth.bf", "must be > 0");
  require(c.depth.th_depth > 0.0, "depth.th_depth", "must be > 0");
  require(c.depth.min_depth >= 0.0, "depth.min_depth", "must be >= 0");
  require(c.depth.max_depth == 0.0 || c.depth.max_depth > c.depth.min_depth, "depth.max_depth",
          "must be 0 (no limit) or > min_depth");
  require(c.depth.max_depth_variation >= 0.0, "depth.max_depth_variation", "must be >= 0");
  require(c.depth.min_init_points >= 10, "depth.min_init_points", "must be >= 10");
  require(c.tracking.max_frames_between_keyframes >= 1, "tracking.max_frames_between_keyframes", "must be >= 1");
  require(c.tracking.min_frames_between_keyframes >= 0 &&
              c.tracking.min_frames_between_keyframes <= c.tracking.max_frames_between_keyframes,
          "tracking.min_frames_between_keyframes", "must be in 0..max_frames_between_keyframes");
  require(c.tracking.ref_ratio_depth > 0.0 && c.tracking.ref_ratio_depth <= 1.0, "tracking.ref_ratio_depth",
          "must be in (0, 1]");
  require(c.tracking.ref_ratio_mono > 0.0 && c.tracking.ref_ratio_mono <= 1.0, "tracking.ref_ratio_mono",
          "must be in (0, 1]");
  require(c.tracking.close_tracked_min >= 0, "tracking.close_tracked_min", "must be >= 0");
  require(c.tracking.close_untracked_min >= 0, "tracking.close_untracked_min", "must be >= 0");
  require(c.tracking.motion_model_radius >= 1, "tracking.motion_model_radius", "must be >= 1");
  require(c.tracking.local_map_radius > 0.0, "tracking.local_map_radius", "must be > 0");
  require(c.tracking.min_motion_matches >= 4, "tracking.min_motion_matches", "must be >= 4");
  require(c.tracking.min_reference_matches >= 4, "tracking.min_reference_matches", "must be >= 4");
  require(c.tracking.min_pose_inliers >= 4, "tracking.min_pose_inliers", "must be >= 4");
  require(c.tracking.min_local_map_inliers >= 4, "tracking.min_local_map_inliers", "must be >= 4");
  require(c.tracking.min_inliers_after_relocalisation >= 4, "tracking.min_inliers_after_relocalisation",
          "must be >= 4");
  require(c.tracking.local_map_max_keyframes >= 1, "tracking.local_map_max_keyframes", "must be >= 1");
  require(c.tracking.local_map_neighbours >= 0, "tracking.local_map_neighbours", "must be >= 0");
  require(c.tracking.reset_if_lost_with_keyframes >= 0, "tracking.reset_if_lost_with_keyframes", "must be >= 0");
  require(c.tracking.max_new_close_points >= 0, "tracking.max_new_close_points", "must be >= 0");
  require(c.mapping.triangulation_neighbours >= 1, "mapping.triangulation_neighbours", "must be >= 1");
  require(c.mapping.fusion_neighbours >= 0, "mapping.fusion_neighbours", "must be >= 0");
  require(c.mapping.ba_iterations_robust >= 0, "mapping.ba_iterations_robust", "must be >= 0");
  require(c.mapping.ba_iterations_refine >= 0, "mapping.ba_iterations_refine", "must be >= 0");
  require(c.mapping.ba_max_local_keyframes >= 1, "mapping.ba_max_local_keyframes", "must be >= 1");
  require(c.mapping.redundant_ratio > 0.0 && c.mapping.redundant_ratio <= 1.0, "mapping.redundant_ratio",
          "must be in (0, 1]");
  require(c.mapping.min_found_ratio >= 0.0 && c.mapping.min_found_ratio <= 1.0, "mapping.min_found_ratio",
          "must be in [0, 1]");
  require(c.mapping.min_covisibility_weight >= 1, "mapping.min_covisibility_weight", "must be >= 1");
  require(c.relocalisation.candidates >= 1, "relocalisation.candidates", "must be >= 1");
  require(c.relocalisation.min_matches >= 6, "relocalisation.min_matches", "must be >= 6");
  require(c.relocalisation.ransac_reprojection_px > 0.0, "relocalisation.ransac_reprojection_px", "must be > 0");
  require(c.relocalisation.ransac_iterations >= 1, "relocalisation.ransac_iterations", "must be >= 1");
  require(c.relocalisation.min_ransac_inliers >= 6, "relocalisation.min_ransac_inliers", "must be >= 6");
  require(c.optimizer.pose_rounds >= 1, "optimizer.pose_rounds", "must be >= 1");
  require(c.optimizer.pose_iterations >= 1, "optimizer.pose_iterations", "must be >= 1");
  require(c.optimizer.chi2_mono > 0.0, "optimizer.chi2_mono", "must be > 0");
  require(c.optimizer.chi2_stereo > 0.0, "optimizer.chi2_stereo", "must be > 0");
  require(c.odometry.prior_sigma_m > 0.0, "odometry.prior_sigma_m", "must be > 0");
  require(c.odometry.prior_sigma_fraction >= 0.0, "odometry.prior_sigma_fraction", "must be >= 0");
  require(c.odometry.max_gap_s > 0.0, "odometry.max_gap_s", "must be > 0");
  require(c.odometry.prior_huber >= 0.0, "odometry.prior_huber", "must be >= 0 (0 = no Huber cost)");
  require(c.odometry.height_sigma_m > 0.0, "odometry.height_sigma_m", "must be > 0");
  require(c.odometry.height_offset_time_s > 0.0, "odometry.height_offset_time_s", "must be > 0");
}

SlamConfig parseSlamConfig(const std::string& yaml_text, const std::string& source_name) {
  // cv::FileStorage insists on its "%YAML:1.0" directive, which plain YAML readers (rosparam,
  // PyYAML) reject; the file stays plain YAML and the directive is added here.
  std::string text = stripComments(yaml_text);
  if (text.rfind("%YAML", 0) != 0) {
    text = "%YAML:1.0\n---\n" + text;
  }
  SlamConfig config;
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(source_name + ": not readable as YAML: " + e.what());
  }
  if (!fs.isOpened()) {
    throw std::runtime_error(source_name + ": not readable as YAML");
  }
  const cv::FileNode root = fs.root();
  if (root.empty() || root.isNone()) {
    validate(config);
    return config;
  }
  if (!root.isMap()) {
    throw std::runtime_error(source_name + ": the top level must be a mapping of sections");
  }
  auto sections = sectionsOf(config);
  std::vector<std::string> section_names;
  for (const auto& s : sections) {
    section_names.emplace_back(s.name);
  }
  for (const auto& name : root.keys()) {
    const Section* section = nullptr;
    for (const auto& s : sections) {
      if (name == s.name) {
        section = &s;
      }
    }
    if (section == nullptr) {
      throw std::runtime_error(source_name + ": " + name + ": unknown section (allowed: " +
                               allowedKeys(section_names) + ")");
    }
    const cv::FileNode node = root[name];
    if (node.isNone()) {
      continue;
    }
    if (!node.isMap()) {
      throw std::runtime_error(source_name + ": " + name + ": expected a mapping");
    }
    std::vector<std::string> field_names;
    for (const auto& f : section->fields) {
      field_names.emplace_back(f.key);
    }
    for (const auto& key : node.keys()) {
      const Field* field = nullptr;
      for (const auto& f : section->fields) {
        if (key == f.key) {
          field = &f;
        }
      }
      const std::string dotted = name + "." + key;
      if (field == nullptr) {
        throw std::runtime_error(source_name + ": " + dotted + ": unknown key (allowed here: " +
                                 allowedKeys(field_names) + ")");
      }
      readField(node[key], *field, source_name + ": " + dotted);
    }
  }
  try {
    validate(config);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source_name + ": " + e.what());
  }
  return config;
}

SlamConfig loadSlamConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path + ": cannot open the SLAM configuration");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parseSlamConfig(buffer.str(), path);
}

}  // namespace wti::slam
