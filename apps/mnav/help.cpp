// The mnav tool's help: one text per command listing every option it takes,
// and the top-level usage. `mnav COMMAND --help` prints the command's.
#include <string>

#include "cli.hpp"

namespace mnav::app {

namespace {

struct Help {
  const char* command;
  const char* synopsis;  // the usage line(s), also in the top-level usage
  const char* details;   // one line per option
};

const Help kHelp[] = {
    {"run",
     "  run SCENARIO.yaml [--policy NAME[:K=V,...]] [--param K=V]... [--seed N] [--threads N] [--out DIR]\n"
     "          [--record-observations] [--video FILE.mp4 [--fps N] [--video-size PX]] [--step-timeout S]\n"
     "      run one episode, print the metrics; with --out write metrics.json,\n"
     "      trajectories.csv, trajectories.png and .svg and replay.html (a page that plays\n"
     "      the run in a browser); with --video a video of the run\n",
     "  --policy NAME[:K=V,...]  the policy of every agent (default: the scenario's),\n"
     "                           with parameters, e.g. orca:time_horizon=5,neighbor_dist=10\n"
     "  --param K=V              a parameter of the policy (repeatable)\n"
     "  --seed N                 the episode seed (default: the scenario's)\n"
     "  --threads N              threads of the policies' act phase (default 1)\n"
     "  --out DIR                write metrics.json, trajectories.csv, trajectories.png, .svg,\n"
     "                           replay.html\n"
     "  --record-observations    with --out: every robot's laser scan and (learned policies) map\n"
     "                           at every step, shown in replay.html for a followed robot\n"
     "                           (about 0.1-0.5 kB per robot per step)\n"
     "  --video FILE             the run as a video, .mp4 or .webm (needs ffmpeg), one frame per step\n"
     "  --fps N                  its frames per second (default: real time, 1 / dt)\n"
     "  --video-size PX          its width = height in pixels, even (default 720)\n"
     "  --step-timeout S         end the run (exit 2, one line naming the policy and the step)\n"
     "                           when a policy's act() takes longer than S seconds\n"},
    {"compare",
     "  compare [SCENARIO.yaml] [--policies A,B:K=V,...] [--param K=V]... [--seed N] [--seeds K]\n"
     "          [--threads N] [--step-timeout S] [--out DIR]\n"
     "      run several policies on one scenario (default: the embedded one)\n",
     "  --policies LIST          policies or variants NAME:K=V[:K=V] (default: every registered\n"
     "                           policy that can be built); each variant is a row, labelled as written\n"
     "  --param K=V              a parameter for every listed policy that declares it (repeatable)\n"
     "  --seed N                 the first seed (default: the scenario's)\n"
     "  --seeds K                run K seeds from --seed on; the table shows means (default 1)\n"
     "  --threads N              threads of the policies' act phase (default 1)\n"
     "  --out DIR                per policy (and per seed when K > 1) the outputs of mnav run,\n"
     "                           replay.html included\n"
     "  --step-timeout S         as mnav run's\n"},
    {"bench",
     "  bench [--policies A,B:K=V,...] [--families F,G] [--agents N,M] [--scenarios FILE,...]\n"
     "        [--seeds K] [--first-seed S] [--param K=V]... [--threads N] [--reference CSV]\n"
     "        [--no-progress] [--step-timeout S] [--out DIR]\n"
     "      policies x scenes x seeds; tables like the paper's II and III\n",
     "  --policies LIST          policies or variants NAME:K=V[:K=V] (default: straight); each a row\n"
     "  --families LIST          benchmark families (default: all; none when --scenarios is given)\n"
     "  --agents LIST            agent counts (default: the paper's per family)\n"
     "  --scenarios FILE,...     your own scenario files, one table each (repeatable); a seed\n"
     "                           varies what the file's policies randomise\n"
     "  --seeds K                seeds per cell (default 5)\n"
     "  --first-seed S           the first seed (default 0)\n"
     "  --param K=V              a parameter for every listed policy that declares it (repeatable)\n"
     "  --threads N              episodes at a time (default: the machine's cores)\n"
     "  --reference CSV          published numbers to print beside ours (results/paper/paper.csv)\n"
     "  --no-progress            no progress line on stderr\n"
     "  --step-timeout S         as mnav run's\n"
     "  --out DIR                episodes.csv, summary.csv, tables.md, time_per_step.png, and\n"
     "                           index.html linking runs/POLICY/TABLE-N/seed-S/{replay.html,metrics.json}\n"},
    {"scenario",
     "  scenario FAMILY --agents N [--seed S] [--policy NAME] [--param K=V]... [--compact]\n"
     "      write a benchmark scenario (circle, corridor, room, random, evacuation) to stdout;\n"
     "      --compact (and any N over 100000) writes the generator (generate:) instead of\n"
     "      the agent list\n",
     "  --agents N               number of robots (required)\n"
     "  --seed S                 the family's randomness (default 0)\n"
     "  --policy NAME            the policy written into the file (default straight)\n"
     "  --param K=V              its parameters (repeatable)\n"},
    {"check",
     "  check SCENARIO.yaml [--out PICTURE.png|.svg] [--strict]\n"
     "      check a scenario without running it: its errors (exit 2), then warnings for\n"
     "      goals no path reaches, goals too close to be held at once and passages\n"
     "      narrower than a robot; draw starts, goals, obstacles and shortest paths\n",
     "  --out FILE               the drawing, PNG or SVG by the name's ending\n"
     "  --strict                 exit 1 when there is any warning\n"},
    {"observe",
     "  observe SCENARIO.yaml --agent I [--map global-map|local-map] [--cells N] [--extent M]\n"
     "          [--extra none|motion] [--steps K] [--policy P] --out DIR\n"
     "      after K steps write what agent I sees: scan.csv, map.csv and observe.png\n",
     "  --agent I                the observing agent (required)\n"
     "  --map NAME               global-map (default) or local-map\n"
     "  --cells N                cells per side (default 250, the paper's)\n"
     "  --extent M               side of the map in metres (default: the whole scene)\n"
     "  --extra none|motion      motion adds heading and speed channels\n"
     "  --steps K                steps to simulate first (default 0)\n"
     "  --policy P               the policy that drives them (default: the scenario's)\n"
     "  --out DIR                scan.csv, map.csv, observe.png (required)\n"},
    {"saliency",
     "  saliency SCENARIO.yaml --agent I --time T [--policy NAME[:K=V,...]] [--param K=V]... [--seed N]\n"
     "           [--sigma CELLS] [--blur CELLS] [--laser-sigma BEAMS] [--laser-blur BEAMS] [--stride N] --out DIR\n"
     "      perturbation saliency (Greydanus et al. 2018) of a learned policy's mean action and value\n"
     "      over agent I's map and laser at time T: saliency.png, map_saliency.csv, laser_saliency.csv,\n"
     "      saliency.json\n",
     "  --agent I                the agent to explain (required)\n"
     "  --time T                 the moment, s, a multiple of dt; the episode runs to it (required)\n"
     "  --policy NAME[:K=V,...]  a learned policy, local-drl or deepmnavigate (default: the agent's\n"
     "                           when it is learned, else deepmnavigate for every agent)\n"
     "  --param K=V              a parameter of the policy (repeatable)\n"
     "  --seed N                 the episode seed (default: the scenario's)\n"
     "  --sigma CELLS            std-dev of the Gaussian mask on the map (default 5/84 of its side)\n"
     "  --blur CELLS             std-dev of the blur the mask blends in (default 3/84 of the side)\n"
     "  --laser-sigma BEAMS      the mask along the laser's beams (default 5/84 of the beams)\n"
     "  --laser-blur BEAMS       the blur along the beams (default 3/84 of the beams)\n"
     "  --stride N               a mask centre every N cells (default 1: every cell)\n"
     "  --out DIR                saliency.png, map_saliency.csv, laser_saliency.csv, saliency.json (required)\n"},
    {"train",
     "  train CONFIG.yaml --out DIR [--resume] [--threads N] [--quiet]\n"
     "      PPO training of local-drl / deepmnavigate; checkpoints in DIR/checkpoints\n",
     "  --out DIR                the run's directory (required)\n"
     "  --resume                 continue from DIR/checkpoints (bit-identical to an uninterrupted run)\n"
     "  --threads N              libtorch threads (default: the configuration's)\n"
     "  --quiet                  no progress lines\n"},
    {"plugins",
     "  plugins\n"
     "      list registered policies, map encoders and sensors with their parameters\n",
     ""},
};

const std::string& usage() {
  static const std::string text = [] {
    std::string s = "usage: mnav [--plugin FILE]... COMMAND [ARGS]\n\ncommands:\n";
    for (const auto& h : kHelp) s += h.synopsis;
    s +=
        "\n"
        "mnav COMMAND --help lists the command's options; mnav --version, the version and commit.\n"
        "Plugins are also loaded from the directories in MNAV_PLUGIN_PATH.\n"
        "Exit status: 0 success, 2 bad input (one line on stderr names the file and field).\n";
    return s;
  }();
  return text;
}

}  // namespace

std::string command_help(const std::string& cmd) {
  for (const auto& h : kHelp) {
    if (cmd != h.command) continue;
    std::string s = std::string("usage: mnav [--plugin FILE]... ") + (h.synopsis + 2) + "\noptions:\n" + h.details;
    return s + "  --plugin FILE            load a policy plugin first (repeatable; also MNAV_PLUGIN_PATH)\n";
  }
  return "";
}

const char* usage_text() { return usage().c_str(); }

}  // namespace mnav::app
