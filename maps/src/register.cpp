#include "mnav/maps/maps.hpp"
#include "mnav/maps/motion_map.hpp"

namespace mnav::maps {

void register_maps(Registries& r) {
  r.maps.add({"global-map",
              "motion-information map in the world frame, centred on the origin (DeepMNavigate eq. map): "
              "1 own disc, 2 other agents, 3 own goal, 4 obstacles; extra=motion adds heading cos/sin and speed channels",
              MotionMapEncoder::params(),
              [](const Params& p) -> std::unique_ptr<MapEncoder> {
                return std::make_unique<MotionMapEncoder>(MapFrame::Global, p);
              }});
  r.maps.add({"local-map",
              "motion-information map centred on the agent, in its frame (+x heading, +y left): "
              "1 own disc, 2 other agents, 3 own goal, 4 obstacles; extra=motion adds heading cos/sin (relative) and speed "
              "channels",
              MotionMapEncoder::params(),
              [](const Params& p) -> std::unique_ptr<MapEncoder> {
                return std::make_unique<MotionMapEncoder>(MapFrame::Local, p);
              }});
}

}  // namespace mnav::maps
