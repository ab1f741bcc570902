// Python bindings of arm_grouping.h, arm_classification.h, rotor_shape.h, hub_search.h,
// rotor_completion.h, python_hypot.h and mask_morphology.h's hub closing: the module
// wind_turbine_inspection._arm_grouping, which grouping.py, rotor_shape.py and detector.py call. The
// parameters are built once per configuration (grouping.pass_parameters, rotor_parameters, detector.py);
// arms go out as grouping.Arm's fields, and the single steps (classify_arms, select_blades, hidden_blade,
// the tips, most_joined_blades) take grouping.Arm objects, read by their attributes.
#include "wind_turbine_inspection/detection/arm_classification.h"
#include "wind_turbine_inspection/detection/arm_grouping.h"
#include "wind_turbine_inspection/detection/hub_search.h"
#include "wind_turbine_inspection/detection/mask_morphology.h"
#include "wind_turbine_inspection/detection/python_hypot.h"
#include "wind_turbine_inspection/detection/rotor_completion.h"
#include "wind_turbine_inspection/detection/rotor_shape.h"

#include "python_arm_fields.h"
#include "python_arrays.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
namespace detection = wind_turbine_inspection::detection;

namespace {

using detection::Arm;
using detection::ArmKind;
using detection::ClassifyParameters;
using detection::GroupingParameters;
using detection::SelectParameters;
using detection::python::ByteArray;
using detection::python::DoubleArray;

ArmKind kindOf(const std::string& name) {
  if (name == "blade") return ArmKind::kBlade;
  if (name == "tower") return ArmKind::kTower;
  if (name == "clutter") return ArmKind::kClutter;
  throw std::invalid_argument("arm kind: expected blade, tower or clutter, got '" + name + "'");
}

cv::Point2d pointOf(const py::object& value, const char* name) {
  const auto p = value.cast<DoubleArray>();
  if (p.size() != 2) throw std::invalid_argument(std::string("arm ") + name + ": expected (u, v)");
  return {p.data()[0], p.data()[1]};
}

// a grouping.Arm as the C++ sees it (by its attributes)
Arm armOf(const py::handle& object) {
  Arm arm;
  arm.index = object.attr("index").cast<int>();
  arm.reason = object.attr("reason").cast<std::string>();
  arm.kind = kindOf(object.attr("kind").cast<std::string>());
  auto number = [&](const char* name) { return object.attr(name).cast<double>(); };
  arm.length = number("length");
  arm.extent = number("extent");
  arm.reach = number("reach");
  arm.taper = number("taper");
  arm.direction = number("direction");
  arm.hub_offset = number("hub_offset");
  arm.outer_taper = number("outer_taper");
  arm.fill = number("fill");
  arm.root_width = number("root_width");
  arm.far_width = number("far_width");
  arm.edge_length = number("edge_length");
  arm.axis_weight = number("axis_weight");
  arm.reaches_border = object.attr("reaches_border").cast<bool>();
  arm.inferred = object.attr("inferred").cast<bool>();
  const py::object tip = object.attr("tip");
  if (!tip.is_none()) {
    arm.has_tip = true;
    arm.tip = pointOf(tip, "tip");
  }
  const py::object axis_point = object.attr("axis_point"), axis_direction = object.attr("axis_direction");
  if (!axis_point.is_none() && !axis_direction.is_none()) {
    arm.has_axis = true;
    arm.axis_point = pointOf(axis_point, "axis_point");
    arm.axis_direction = pointOf(axis_direction, "axis_direction");
    const py::object full = object.attr("full_direction");  // none: the tip walk goes without one
    arm.full_direction = full.is_none() ? cv::Point2d(0.0, 0.0) : pointOf(full, "full_direction");
  }
  const py::object line = object.attr("centre_line");
  if (!line.is_none()) {
    const auto c = line.cast<DoubleArray>();
    if (c.size() > 0 && (c.ndim() != 2 || c.shape(1) != 2))
      throw std::invalid_argument("arm centre_line: expected an N x 2 array");
    for (py::ssize_t i = 0; c.size() > 0 && i < c.shape(0); ++i) arm.centre_line.emplace_back(c.at(i, 0), c.at(i, 1));
  }
  using IdArray = py::array_t<py::ssize_t, py::array::c_style | py::array::forcecast>;
  const auto ids = object.attr("segment_ids").cast<IdArray>();
  for (py::ssize_t i = 0; i < ids.size(); ++i) arm.segment_ids.push_back(static_cast<int>(ids.data()[i]));
  return arm;
}

// the tip and length a tip's walk or extension gave, written back to the grouping.Arm
void setTip(const py::handle& object, const Arm& arm) {
  object.attr("tip") = detection::python::pointOrNone(arm.has_tip, arm.tip);
  object.attr("length") = arm.length;
}

std::vector<Arm> armsOf(const py::sequence& objects) {
  std::vector<Arm> arms;
  for (const py::handle object : objects) arms.push_back(armOf(object));
  return arms;
}

void classifyArms(const py::sequence& objects, const ClassifyParameters& parameters) {
  std::vector<Arm> arms = armsOf(objects);
  detection::classifyArms(arms, parameters);
  for (size_t k = 0; k < arms.size(); ++k) {
    objects[k].attr("kind") = detection::armKindName(arms[k].kind);
    objects[k].attr("reason") = arms[k].reason;
  }
}

std::vector<int> selectBlades(const py::sequence& objects, double hub_u, double hub_v,
                              const SelectParameters& parameters) {
  return detection::selectBlades(armsOf(objects), {hub_u, hub_v}, parameters);
}

std::optional<detection::MaskBounds> boundsOf(const std::optional<std::array<int, 4>>& bounds) {
  if (!bounds) return std::nullopt;
  const auto& b = *bounds;
  return detection::MaskBounds(b[0], b[1], b[2], b[3]);
}

py::tuple polarGeometry(int height, int width, double hub_u, double hub_v, double disk_radius, int rays,
                        double ray_step_px, double ray_gap_px, double scale, std::optional<double> max_radius,
                        const std::optional<std::array<int, 4>>& bounds) {
  detection::PolarParameters p;
  p.rays = rays;
  p.ray_step_px = ray_step_px;
  p.ray_gap_px = ray_gap_px;
  p.scale = scale;
  const detection::PolarGeometry g =
      detection::polarGeometry({width, height}, {hub_u, hub_v}, disk_radius, p, max_radius, boundsOf(bounds));
  return py::make_tuple(g.radius, g.columns, g.radius_step, g.disk_radius, g.start, g.gap);
}

// grouping.Arm's fields, with the kind and the edge segments the decisions gave
py::dict groupedArmFields(const Arm& arm) {
  py::dict fields = detection::python::armFields(arm);
  fields["kind"] = detection::armKindName(arm.kind);
  py::array_t<py::ssize_t> ids(static_cast<py::ssize_t>(arm.segment_ids.size()));
  for (size_t k = 0; k < arm.segment_ids.size(); ++k) ids.mutable_at(k) = arm.segment_ids[k];
  fields["segment_ids"] = ids;
  fields["edge_length"] = arm.edge_length;
  fields["inferred"] = arm.inferred;
  return fields;
}

py::list armsFields(const std::vector<Arm>& arms) {
  py::list out;
  for (const Arm& arm : arms) out.append(groupedArmFields(arm));
  return out;
}

py::tuple groupArms(const ByteArray& mask, double hub_u, double hub_v, double disk_radius,
                    const GroupingParameters& parameters, std::optional<double> max_radius,
                    const std::optional<std::array<int, 4>>& bounds, const std::optional<DoubleArray>& segments) {
  const cv::Mat borrowed = detection::python::borrowMask(mask, "mask");
  std::vector<detection::SegmentPx> lines;
  if (segments) lines = detection::python::segmentsOf(*segments);
  const detection::ArmsAroundHub found = detection::groupArms(
      borrowed, {hub_u, hub_v}, disk_radius, parameters, max_radius, boundsOf(bounds), segments ? &lines : nullptr);
  return py::make_tuple(armsFields(found.arms), found.blades, found.disk_radius);
}

py::object pairOf(const cv::Point2d& p) { return py::make_tuple(p.x, p.y); }

py::object tracedFields(const std::vector<detection::TracedPass>& trace) {
  py::list out;
  for (const detection::TracedPass& pass : trace) out.append(py::make_tuple(pairOf(pass.hub), armsFields(pass.arms)));
  return std::move(out);
}

// ([(support, (u, v), reach, root_width)], the passes traced or None)
py::tuple coarseCandidates(const ByteArray& mask, const ByteArray& small,
                           const std::vector<std::array<double, 2>>& guesses, const DoubleArray& segments,
                           const GroupingParameters& coarse_pass,
                           const detection::HubSearchParameters& parameters,
                           const std::optional<std::array<int, 4>>& small_bounds, bool trace) {
  std::vector<cv::Point2d> points;
  for (const auto& g : guesses) points.emplace_back(g[0], g[1]);
  std::vector<detection::TracedPass> traced;
  const auto candidates = detection::coarseCandidates(
      detection::python::borrowMask(mask, "mask"), detection::python::borrowMask(small, "small"), points,
      detection::python::segmentsOf(segments), coarse_pass, parameters, boundsOf(small_bounds),
      trace ? &traced : nullptr);
  py::list out;
  for (const detection::HubCandidate& c : candidates)
    out.append(py::make_tuple(c.support, pairOf(c.hub), c.reach, c.root_width));
  return py::make_tuple(out, trace ? tracedFields(traced) : py::object(py::none()));
}

// (None or ((u, v), arms, blades, blades_in_arms, blade_indices, residuals), the passes traced or None)
py::tuple refineHub(const ByteArray& mask, double hub_u, double hub_v, double max_radius,
                    const std::optional<std::array<int, 4>>& bounds, const DoubleArray& segments,
                    const GroupingParameters& fine_pass, const detection::HubSearchParameters& parameters, bool trace) {
  std::vector<detection::TracedPass> traced;
  const auto refined = detection::refineHub(detection::python::borrowMask(mask, "mask"), {hub_u, hub_v}, max_radius,
                                            boundsOf(bounds), detection::python::segmentsOf(segments), fine_pass,
                                            parameters, trace ? &traced : nullptr);
  py::object result = py::none();
  if (refined) {
    py::array_t<double> residuals(static_cast<py::ssize_t>(refined->residuals.size()), refined->residuals.data());
    result = py::make_tuple(pairOf(refined->hub), armsFields(refined->arms), armsFields(refined->blades),
                            refined->blades_in_arms, refined->blade_indices, residuals);
  }
  return py::make_tuple(result, trace ? tracedFields(traced) : py::object(py::none()));
}

detection::HubSearchParameters hubSearchParameters(bool axis_from_edges, bool least_squares, double tower_axis_weight,
                                                   double hub_blob_factor, int iterations, int n_blades,
                                                   int min_blades_seen, double accept_residual_px, double coarse_scale,
                                                   double coarse_slack_px) {
  if (!(coarse_scale > 0.0)) throw std::invalid_argument("coarse_scale must be positive");
  detection::HubSearchParameters p;
  p.axis_from_edges = axis_from_edges;
  p.least_squares = least_squares;
  p.tower_axis_weight = tower_axis_weight;
  p.hub_blob_factor = hub_blob_factor;
  p.iterations = iterations;
  p.n_blades = n_blades;
  p.min_blades_seen = min_blades_seen;
  p.accept_residual_px = accept_residual_px;
  p.coarse_scale = coarse_scale;
  p.coarse_slack_px = coarse_slack_px;
  return p;
}

ClassifyParameters classifyParameters(double slack_px, double radial_tolerance_px, double radial_tolerance,
                                      double min_blade_length_px, double min_taper, double min_mask_fill,
                                      double max_width_ratio, double foreshortened_taper, double min_relative_length,
                                      double foreshortened_min_relative, bool reject_tower, double tower_min_widening,
                                      double tower_max_tilt_rad) {
  ClassifyParameters p;
  p.slack_px = slack_px;
  p.radial_tolerance_px = radial_tolerance_px;
  p.radial_tolerance = radial_tolerance;
  p.min_blade_length_px = min_blade_length_px;
  p.min_taper = min_taper;
  p.min_mask_fill = min_mask_fill;
  p.max_width_ratio = max_width_ratio;
  p.foreshortened_taper = foreshortened_taper;
  p.min_relative_length = min_relative_length;
  p.foreshortened_min_relative = foreshortened_min_relative;
  p.reject_tower = reject_tower;
  p.tower_min_widening = tower_min_widening;
  p.tower_max_tilt_rad = tower_max_tilt_rad;
  return p;
}

SelectParameters selectParameters(int n_blades, double min_separation_rad, bool rotor_shape,
                                  double min_foreshortening) {
  if (n_blades < 1) throw std::invalid_argument("n_blades must be at least 1");
  SelectParameters p;
  p.n_blades = n_blades;
  p.min_separation_rad = min_separation_rad;
  p.rotor_shape = rotor_shape;
  p.min_foreshortening = min_foreshortening;
  return p;
}

GroupingParameters groupingParameters(int rays, double ray_step_px, double ray_gap_px, double scale,
                                      double min_ray_px, double min_length_px, double arm_margin_rad,
                                      double width_jump, double width_bulge_px, double min_taper,
                                      double root_fraction, double tip_fraction, const ClassifyParameters& classify,
                                      const SelectParameters& select, double radial_tolerance,
                                      double max_edge_turn_rad) {
  if (rays < 4) throw std::invalid_argument("rays must be at least 4");
  if (!(ray_step_px > 0.0) || !(scale > 0.0)) throw std::invalid_argument("ray_step_px and scale must be positive");
  GroupingParameters p;
  p.polar.rays = rays;
  p.polar.ray_step_px = ray_step_px;
  p.polar.ray_gap_px = ray_gap_px;
  p.polar.scale = scale;
  p.arms.min_ray_px = min_ray_px;
  p.arms.min_length_px = min_length_px;
  p.arms.arm_margin_rad = arm_margin_rad;
  p.arms.width_jump = width_jump;
  p.arms.width_bulge_px = width_bulge_px;
  p.arms.min_taper = min_taper;
  p.arms.root_fraction = root_fraction;
  p.arms.tip_fraction = tip_fraction;
  p.arms.scale = scale;
  p.classify = classify;
  p.select = select;
  p.radial_tolerance = radial_tolerance;
  p.max_edge_turn_rad = max_edge_turn_rad;
  return p;
}

detection::RotorParameters rotorParameters(double close_factor, bool trace_tip, double max_tip_turn_rad,
                                           bool infer_hidden_blade, double tower_max_tilt_deg,
                                           const SelectParameters& select, int min_blades_seen) {
  detection::RotorParameters p;
  p.close_factor = close_factor;
  p.trace_tip = trace_tip;
  p.max_tip_turn_rad = max_tip_turn_rad;
  p.infer_hidden_blade = infer_hidden_blade;
  p.tower_max_tilt_deg = tower_max_tilt_deg;
  p.select = select;
  p.min_blades_seen = min_blades_seen;
  return p;
}

py::object hiddenBlade(const py::sequence& blades, const py::sequence& arms, double hub_u, double hub_v,
                       const detection::RotorParameters& parameters) {
  const auto hidden = detection::hiddenBlade(armsOf(blades), armsOf(arms), {hub_u, hub_v}, parameters);
  return hidden ? py::object(groupedArmFields(*hidden)) : py::object(py::none());
}

void followTip(const ByteArray& mask, const py::handle& object, double hub_u, double hub_v, double max_turn,
               double step_px, int max_steps) {
  Arm arm = armOf(object);
  detection::followTip(detection::python::borrowMask(mask, "mask"), arm, {hub_u, hub_v}, max_turn, step_px, max_steps);
  setTip(object, arm);
}

void extendTipToEdges(const py::handle& object, const DoubleArray& segments, double hub_u, double hub_v) {
  Arm arm = armOf(object);
  const std::vector<detection::SegmentPx> lines = detection::python::segmentsOf(segments);
  for (int id : arm.segment_ids)
    if (id < 0 || static_cast<size_t>(id) >= lines.size()) throw std::invalid_argument("arm segment_ids: out of range");
  detection::extendTipToEdges(arm, lines, {hub_u, hub_v});
  setTip(object, arm);
}

// (None or (closed mask, (u, v), blades, hidden or None, residuals), coarse passes, fine passes (None
// untraced))
py::tuple findRotor(const ByteArray& mask, const ByteArray& small, const std::vector<std::array<double, 2>>& guesses,
                    const DoubleArray& segments, const GroupingParameters& coarse_pass,
                    const GroupingParameters& fine_pass, const detection::HubSearchParameters& search,
                    const detection::RotorParameters& rotor_parameters,
                    const std::optional<std::array<int, 4>>& small_bounds, bool trace) {
  const cv::Mat image = detection::python::borrowMask(mask, "mask");
  const std::vector<detection::SegmentPx> lines = detection::python::segmentsOf(segments);
  std::vector<cv::Point2d> points;
  for (const auto& g : guesses) points.emplace_back(g[0], g[1]);
  std::vector<detection::TracedPass> coarse_trace, fine_trace;
  const auto candidates =
      detection::coarseCandidates(image, detection::python::borrowMask(small, "small"), points, lines, coarse_pass,
                                  search, boundsOf(small_bounds), trace ? &coarse_trace : nullptr);
  const auto rotor = detection::bestRotor(image, candidates, lines, fine_pass, search, rotor_parameters,
                                          trace ? &fine_trace : nullptr);
  py::object result = py::none();
  if (rotor) {
    py::array_t<double> residuals(static_cast<py::ssize_t>(rotor->residuals.size()), rotor->residuals.data());
    // the closed mask: the input's own array when nothing was closed
    const py::object closed =
        rotor->mask.data == image.data ? py::object(mask) : py::object(detection::python::toArray(rotor->mask));
    result = py::make_tuple(closed, pairOf(rotor->hub), armsFields(rotor->blades),
                            rotor->hidden ? py::object(groupedArmFields(*rotor->hidden)) : py::object(py::none()),
                            residuals);
  }
  py::object none = py::none();
  return py::make_tuple(result, trace ? tracedFields(coarse_trace) : none, trace ? tracedFields(fine_trace) : none);
}

py::array_t<uint8_t> closeAround(const ByteArray& mask, double u, double v, double size) {
  const cv::Mat image = detection::python::borrowMask(mask, "mask");
  return detection::python::toArray(detection::closeAround(image, {u, v}, size));
}

py::array_t<uint8_t> closeHub(const ByteArray& mask, double u, double v, double size) {
  const cv::Mat image = detection::python::borrowMask(mask, "mask");
  return detection::python::toArray(detection::closeHub(image, {u, v}, size));
}

}  // namespace

PYBIND11_MODULE(_arm_grouping, m) {
  m.doc() = "One grouping pass round a hub guess, the arms' classification, the blades' selection (arm_grouping.h).";
  py::class_<ClassifyParameters>(m, "ClassifyParameters")
      .def(py::init(&classifyParameters), py::kw_only(), py::arg("slack_px"), py::arg("radial_tolerance_px"),
           py::arg("radial_tolerance"), py::arg("min_blade_length_px"), py::arg("min_taper"), py::arg("min_mask_fill"),
           py::arg("max_width_ratio"), py::arg("foreshortened_taper"), py::arg("min_relative_length"),
           py::arg("foreshortened_min_relative"), py::arg("reject_tower"), py::arg("tower_min_widening"),
           py::arg("tower_max_tilt_rad"))
      .def_readonly("slack_px", &ClassifyParameters::slack_px)
      .def_readonly("min_blade_length_px", &ClassifyParameters::min_blade_length_px);
  py::class_<SelectParameters>(m, "SelectParameters")
      .def(py::init(&selectParameters), py::kw_only(), py::arg("n_blades"), py::arg("min_separation_rad"),
           py::arg("rotor_shape"), py::arg("min_foreshortening"))
      .def_readonly("n_blades", &SelectParameters::n_blades)
      .def_readonly("rotor_shape", &SelectParameters::rotor_shape);
  py::class_<GroupingParameters>(m, "GroupingParameters")
      .def(py::init(&groupingParameters), py::kw_only(), py::arg("rays"), py::arg("ray_step_px"),
           py::arg("ray_gap_px"), py::arg("scale"), py::arg("min_ray_px"), py::arg("min_length_px"),
           py::arg("arm_margin_rad"), py::arg("width_jump"), py::arg("width_bulge_px"), py::arg("min_taper"),
           py::arg("root_fraction"), py::arg("tip_fraction"), py::arg("classify"), py::arg("select"),
           py::arg("radial_tolerance"), py::arg("max_edge_turn_rad"))
      .def_readonly("classify", &GroupingParameters::classify)
      .def_readonly("select", &GroupingParameters::select);
  py::class_<detection::HubSearchParameters>(m, "HubSearchParameters")
      .def(py::init(&hubSearchParameters), py::kw_only(), py::arg("axis_from_edges"), py::arg("least_squares"),
           py::arg("tower_axis_weight"), py::arg("hub_blob_factor"), py::arg("iterations"), py::arg("n_blades"),
           py::arg("min_blades_seen"), py::arg("accept_residual_px"), py::arg("coarse_scale"),
           py::arg("coarse_slack_px"))
      .def_readonly("iterations", &detection::HubSearchParameters::iterations);
  m.def("coarse_candidates", &coarseCandidates, py::arg("mask"), py::arg("small"), py::arg("guesses"),
        py::arg("segments"), py::arg("coarse_pass"), py::arg("parameters"), py::arg("small_bounds"),
        py::arg("trace") = false,
        "([(support, (u, v), reach, root_width)], traced passes or None): the first guesses looked at on the shrunk "
        "mask.");
  m.def("refine_hub", &refineHub, py::arg("mask"), py::arg("hub_u"), py::arg("hub_v"), py::arg("max_radius"),
        py::arg("bounds"), py::arg("segments"), py::arg("fine_pass"), py::arg("parameters"), py::arg("trace") = false,
        "(None or ((u, v), arms, blades, blades_in_arms, blade_indices, residuals), traced passes or None): "
        "full-resolution passes from a candidate's hub.");
  py::class_<detection::RotorParameters>(m, "RotorParameters")
      .def(py::init(&rotorParameters), py::kw_only(), py::arg("close_factor"), py::arg("trace_tip"),
           py::arg("max_tip_turn_rad"), py::arg("infer_hidden_blade"), py::arg("tower_max_tilt_deg"),
           py::arg("select"), py::arg("min_blades_seen"));
  m.def("find_rotor", &findRotor, py::arg("mask"), py::arg("small"), py::arg("guesses"), py::arg("segments"),
        py::arg("coarse_pass"), py::arg("fine_pass"), py::arg("search"), py::arg("rotor"), py::arg("small_bounds"),
        py::arg("trace") = false,
        "(None or (closed mask, (u, v), blades, hidden or None, residuals), coarse passes, fine passes): the hub "
        "search and the rotor made of its best candidate.");
  m.def("choose_rotor", [](const std::vector<double>& supports, const std::vector<std::optional<int>>& counts,
                           int n_blades) {
          if (counts.size() != supports.size()) throw std::invalid_argument("one blade count a candidate");
          std::vector<size_t> tried;
          auto evaluate = [&](size_t i) -> std::optional<detection::Rotor> {
            tried.push_back(i);
            if (!counts[i]) return std::nullopt;
            detection::Rotor rotor;
            rotor.hub = {static_cast<double>(i), 0.0};  // which candidate it is
            rotor.blades.resize(static_cast<size_t>(std::max(0, *counts[i])));
            return rotor;
          };
          const auto chosen = detection::chooseRotor(supports, n_blades, evaluate);
          const py::object winner =
              chosen ? py::object(py::int_(static_cast<size_t>(chosen->hub.x))) : py::object(py::none());
          return py::make_tuple(winner, tried);
        }, py::arg("supports"), py::arg("counts"), py::arg("n_blades"),
        "(the winner or None, the candidates tried in order): find_rotor's choice among candidates whose rotors "
        "account for `counts` blades (None: no rotor).");
  m.def("hidden_blade", &hiddenBlade, py::arg("blades"), py::arg("arms"), py::arg("hub_u"), py::arg("hub_v"),
        py::arg("parameters"), "grouping.Arm's fields of the blade hidden by the tower, or None.");
  m.def("follow_tip", &followTip, py::arg("mask"), py::arg("arm"), py::arg("hub_u"), py::arg("hub_v"),
        py::arg("max_turn"), py::arg("step_px") = 2.0, py::arg("max_steps") = 2000,
        "The grouping.Arm's tip walked out along the mask (its tip and length set).");
  m.def("extend_tip_to_edges", &extendTipToEdges, py::arg("arm"), py::arg("segments"), py::arg("hub_u"),
        py::arg("hub_v"), "The grouping.Arm's tip moved out along its edge segments (its tip and length set).");
  m.def("most_joined_blades", [](const ByteArray& mask, const py::sequence& blades) {
          return detection::mostJoinedBlades(detection::python::borrowMask(mask, "mask"), armsOf(blades));
        }, py::arg("mask"), py::arg("blades"), "How many of the blades the mask holds in one piece.");
  m.def("close_around", &closeAround, py::arg("mask"), py::arg("u"), py::arg("v"), py::arg("size"),
        "The mask closed by an ellipse `size` px across in a window round (u, v).");
  m.def("close_hub", &closeHub, py::arg("mask"), py::arg("u"), py::arg("v"), py::arg("size"),
        "close_around, with larger ellipses while the hub is in a hole.");
  m.def("hypot", &detection::pythonHypot, py::arg("x"), py::arg("y"),
        "math.hypot's value, from the C++ (python_hypot.h).");
  m.def("mask_near", [](const ByteArray& mask, double u, double v, int radius) {
          return detection::maskNear(detection::python::borrowMask(mask, "mask"), {u, v}, radius);
        }, py::arg("mask"), py::arg("u"), py::arg("v"), py::arg("radius"),
        "Whether the mask has a pixel within `radius` of (u, v).");
  m.def("foreshortening", &detection::rotorForeshortening, py::arg("angles"),
        "The foreshortening of the most face-on view of a three-bladed rotor with blades in these directions.");
  m.def("can_be_one_rotor", &detection::canBeOneRotor, py::arg("tip_angles"), py::arg("parameters"));
  m.def("classify_arms", &classifyArms, py::arg("arms"), py::arg("parameters"),
        "Sets each grouping.Arm's kind and reason.");
  m.def("select_blades", &selectBlades, py::arg("arms"), py::arg("hub_u"), py::arg("hub_v"), py::arg("parameters"),
        "Indices of the blades kept among the grouping.Arm objects, best first.");
  m.def("polar_geometry", &polarGeometry, py::arg("height"), py::arg("width"), py::arg("hub_u"), py::arg("hub_v"),
        py::arg("disk_radius"), py::arg("rays"), py::arg("ray_step_px"), py::arg("ray_gap_px"), py::arg("scale"),
        py::arg("max_radius") = py::none(), py::arg("bounds") = py::none(),
        "(radius, columns, radius_step, disk_radius, start, gap) of the polar view round the hub.");
  m.def("group_arms", &groupArms, py::arg("mask"), py::arg("hub_u"), py::arg("hub_v"), py::arg("disk_radius"),
        py::arg("parameters"), py::arg("max_radius") = py::none(), py::arg("bounds") = py::none(),
        py::arg("segments") = py::none(),
        "(arms as grouping.Arm's fields, indices of the blades best first, the disk radius): one pass round the hub.");
}
