// The tracking states, as published: not initialised (no map yet), OK, lost (relocalising).
#pragma once

namespace wti::slam {

enum class TrackingState { NOT_INITIALISED, OK, LOST };

inline const char* toString(TrackingState state) {
  switch (state) {
    case TrackingState::NOT_INITIALISED:
      return "NOT_INITIALISED";
    case TrackingState::OK:
      return "OK";
    case TrackingState::LOST:
      return "LOST";
  }
  return "UNKNOWN";
}

}  // namespace wti::slam
