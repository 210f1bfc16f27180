#include "mnav/sensors/laser2d.hpp"
#include "mnav/sensors/sensors.hpp"

namespace mnav::sensors {

void register_sensors(Registries& r) {
  r.sensors.add({"laser2d",
                 "2-D laser: beams over a field of view centred on the heading, exact hits on "
                 "agent discs and obstacle edges; last `frames` scans, range / max range in [0, 1]",
                 Laser2D::params(),
                 [](const Params& p) -> std::unique_ptr<Sensor> { return std::make_unique<Laser2D>(p); }});
}

}  // namespace mnav::sensors
