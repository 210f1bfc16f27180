// A higher-level planner driving mnav step by step (docs/embedding.md):
// robots in a room with pillars each follow a tour of three stations; on
// arrival the planner gives the next one (set_goal), a robot whose tour is
// done leaves the floor (remove_agent), and new robots join at a dock while
// the run goes on (add_agent, when the dock is free). NH-ORCA with its
// roadmap guide does the local and global collision avoidance.
//
// usage: waypoints [SEED]   exit 0 when every robot finished its tour with
// no collision, 1 otherwise.
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

#include <mnav/baselines/baselines.hpp>
#include <mnav/core/error.hpp>
#include <mnav/core/simulation.hpp>

int main(int argc, char** argv) {
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 0;
  mnav::Registries reg;  // outlives the simulation
  mnav::baselines::register_baselines(reg);

  // The floor: the room benchmark; its starts and goals are valid stations.
  mnav::Scenario sc = mnav::generate_scenario("room", 6, seed);
  sc.config.time_limit = 600.0;
  sc.policy = {"nh-orca", {{"roadmap", "true"}}};
  std::vector<mnav::Vec2> stations;
  for (const auto& a : sc.agents) stations.push_back(a.start), stations.push_back(a.goal);
  const auto tour_of = [&](std::size_t robot) {  // three stations, different per robot
    std::vector<mnav::Vec2> t;
    for (std::size_t k = 1; k <= 3; ++k) t.push_back(stations[(robot * 5 + k * 3) % stations.size()]);
    return t;
  };

  mnav::Simulation sim(sc, reg);
  std::map<mnav::AgentId, std::vector<mnav::Vec2>> tours;  // stations still to visit
  std::map<mnav::AgentId, int> visited;
  int collided = 0, finished = 0;
  for (mnav::AgentId i = 0; i < sc.agents.size(); ++i) tours[i] = tour_of(i);
  sim.on_event([&](const mnav::AgentEvent& e) {
    if (e.status == mnav::AgentStatus::Collided) ++collided;
    if (e.status != mnav::AgentStatus::Arrived) return;
    ++visited[e.agent];
    auto& left = tours[e.agent];
    if (left.empty()) {  // tour done: off the floor
      sim.remove_agent(e.agent);
      ++finished;
      return;
    }
    sim.set_goal(e.agent, left.front());
    left.erase(left.begin());
  });

  // Three more robots join at the dock (the first robot's start), one at a
  // time, once the dock is free.
  const mnav::Vec2 dock = sc.agents[0].start;
  int to_join = 3, joined = 0;
  for (long tick = 1; tick <= 20000; ++tick) {
    if (to_join > 0 && tick % 50 == 0) {
      try {
        auto tour = tour_of(sim.scene().num_agents());
        const mnav::AgentId id = sim.add_agent({dock, 0.0, tour.front(), sc.robot, {}});
        tour.erase(tour.begin());
        tours[id] = tour;
        --to_join;
        ++joined;
      } catch (const mnav::Error&) {
        // The dock is taken: try again later.
      }
    }
    if (sim.scene().done() && to_join == 0) break;
    sim.step();  // a no-op while nobody is on the floor
  }
  const int robots = static_cast<int>(sc.agents.size()) + joined;
  std::printf("waypoints: %d robots (%d joined during the run), %d finished their tours, %d collided, t = %.1f s\n",
              robots, joined, finished, collided, sim.scene().time());
  return finished == robots && collided == 0 ? 0 : 1;
}
