// The sparse map branch (docs/learning.md, "Sparse map branch").
//
// A 7x7 'SAME' convolution maps a region of constant input to a constant
// output except within 3 cells of where the input changes (or of the zero
// padding); ReLU keeps that; a 3x3/2 max-pool maps a constant region to
// the same constant. So every layer's activations of a map equal those of
// a base map except on an "active set" of cells: the cells where the input
// differs from the base, grown by 3 per convolution and mapped through each
// pool. The evaluation is organised in "slots", each an activation map
// given as its base plus its own active cells:
//
//   * the infinite empty plane: one constant vector per layer (u_l), a
//     function of the weights (u_0 = 0, u_{l+1} = relu(b + sum W u_l));
//   * slot 0, the empty map: its base is the plane, its active cells the
//     ones near the map's border (the zero padding differs from u_l);
//   * optionally slot 1, the scene shared by most maps of the batch (the
//     global map: every robot's map is the same scene except its own disc and
//     its goal): the cells where it differs from the empty map;
//   * one slot per map, based on the shared scene (or the empty map).
//
// Every table of activations holds rows of C channels: row 0 the plane's
// constant, row 1 the padding (0 for a convolution, -inf for a pool), then
// the active rows of every slot. A layer is one gather of the 7x7xC patches
// of all active cells (index_select), one matrix product, ReLU, one gather
// of the 3x3 pool windows and a max; the index plans are built once per
// batch on the CPU (shared by the actor's and the critic's map branch). The
// FC layer is FC(plane) + sum over the slots of the chain of
// W[:, active] (x - base)[active] (an embedding bag with per-entry
// weights). Everything is libtorch autograd, so training gets exact
// gradients through the same computation.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "network.hpp"

namespace mnav::policies {

struct SparseMapPlan {
  int64_t shared = 1;     ///< slots 0 .. shared-1 form the base chain
  int64_t maps = 0;       ///< the map slots follow
  torch::Tensor in_rows;  ///< [R0, C] the input's active rows (all slots)
  struct Layer {
    torch::Tensor conv_idx, pool_idx;  // rows of the input / conv tables
    int64_t r_conv = 0, r_pool = 0;
  } layer[3];
  torch::Tensor base_rows;       ///< [R3] the base row of each final active row
  torch::Tensor fc_idx, fc_off;  ///< embedding-bag indices / offsets, a bag per slot
  // Training: the deltas scattered into a dense [slots, |U| * 20] matrix over
  // the union U of the final active cells, times W's columns of U (the
  // embedding bag's backward would allocate 128 floats per index).
  torch::Tensor fc_scatter, fc_cols;
  int64_t fc_union = 0;
  int64_t n3 = 0;
  double cost_sparse = 0, cost_dense = 0, cost_window = 0;
  bool indexed = false;                ///< the index plans below are built
  std::array<int64_t, 4> win{};        ///< r0, c0, rows, cols of that window
};

namespace {

constexpr int32_t kConst = 0, kPad = 1, kFirst = 2;
// Multiply-adds per second of the windowed evaluation (oneDNN) over the
// sparse one (gathers + GEMM), measured on this machine (BENCHMARKS.md).
constexpr double kWindowSpeed = 4.0, kWindowSpeedTrain = 20.0;

// A slot's cells at one stage and, for the shared slots, the row of every
// cell of the map (its own row, else its base's).
struct Stage {
  int64_t n = 0;
  std::vector<std::vector<int32_t>> cells;      // per slot, its active cells
  std::vector<int32_t> start;                   // per slot, the table row of cells[s][0]
  std::vector<std::vector<int32_t>> resolved;   // per shared slot, n*n rows
};

// Fills st.start (rows from kFirst, slot after slot) and the shared slots'
// resolved grids.
void assign_rows(Stage& st, int64_t shared) {
  const std::size_t S = st.cells.size();
  st.start.assign(S, 0);
  int32_t row = kFirst;
  for (std::size_t s = 0; s < S; ++s) {
    st.start[s] = row;
    row += static_cast<int32_t>(st.cells[s].size());
  }
  st.resolved.assign(static_cast<std::size_t>(shared), {});
  for (int64_t s = 0; s < shared; ++s) {
    auto& g = st.resolved[static_cast<std::size_t>(s)];
    if (s == 0) g.assign(static_cast<std::size_t>(st.n * st.n), kConst);
    else g = st.resolved[static_cast<std::size_t>(s - 1)];
    const auto& c = st.cells[static_cast<std::size_t>(s)];
    for (std::size_t k = 0; k < c.size(); ++k) g[static_cast<std::size_t>(c[k])] = st.start[s] + static_cast<int32_t>(k);
  }
}

// Row lookup for slot s: its own rows (scratch grid `own`, filled for map
// slots) else its base's resolved grid.
struct Lookup {
  const Stage& st;
  int64_t shared;
  std::vector<int32_t>& own;  // n*n, -1 where not own
  std::size_t slot = 0;
  void set(std::size_t s) {
    slot = s;
    if (static_cast<int64_t>(s) < shared) return;
    const auto& c = st.cells[s];
    for (std::size_t k = 0; k < c.size(); ++k) own[static_cast<std::size_t>(c[k])] = st.start[s] + static_cast<int32_t>(k);
  }
  void clear() {
    if (static_cast<int64_t>(slot) < shared) return;
    for (int32_t c : st.cells[slot]) own[static_cast<std::size_t>(c)] = -1;
  }
  int32_t row(int64_t cell) const {
    const auto i = static_cast<std::size_t>(cell);
    if (static_cast<int64_t>(slot) < shared) return st.resolved[slot][i];
    const int32_t o = own[i];
    return o >= 0 ? o : st.resolved[static_cast<std::size_t>(shared - 1)][i];
  }
};

// Rows `idx` of x [R, C]: gather, whose backward is one scatter-add kernel
// (index_select's backward, index_add_, is a loop of per-row tensor ops in
// libtorch 1.13: ten times slower here).
torch::Tensor rows_of(const torch::Tensor& x, const torch::Tensor& idx) {
  if (!torch::GradMode::is_enabled()) return x.index_select(0, idx);  // faster forward
  return x.gather(0, idx.view({-1, 1}).expand({idx.size(0), x.size(1)}));
}

torch::Tensor to_tensor(const std::vector<int64_t>& v) {
  auto t = torch::empty({static_cast<int64_t>(v.size())}, torch::kLong);
  std::copy(v.begin(), v.end(), t.data_ptr<int64_t>());
  return t;
}

// The shared scene of a batch: the cells whose values (all channels) are the
// same in over half of the maps, with those values; empty when that would
// not save work.
struct Scene {
  std::vector<int32_t> cells;
  std::vector<float> values;  // cells x C
};

struct MapCells {
  std::vector<int32_t> cells;
  std::vector<float> values;  // cells x C
};

MapCells cells_of(const SparseMapBatch& b, int64_t k, std::vector<int32_t>& own) {
  const int64_t per = int64_t{b.cells} * b.cells, C = b.channels;
  MapCells m;
  for (int64_t e = b.begin[static_cast<std::size_t>(k)]; e < b.begin[static_cast<std::size_t>(k + 1)]; ++e) {
    const int64_t idx = b.index[static_cast<std::size_t>(e)], ch = idx / per, cell = idx % per;
    int32_t& o = own[static_cast<std::size_t>(cell)];
    if (o < 0) {
      o = static_cast<int32_t>(m.cells.size());
      m.cells.push_back(static_cast<int32_t>(cell));
      m.values.resize(m.values.size() + static_cast<std::size_t>(C), 0.0f);
    }
    m.values[static_cast<std::size_t>(o * C + ch)] = b.value[static_cast<std::size_t>(e)];
  }
  for (int32_t c : m.cells) own[static_cast<std::size_t>(c)] = -1;
  return m;
}

Scene shared_scene(const std::vector<MapCells>& maps, int64_t C, int64_t cells) {
  Scene sc;
  if (maps.size() < 4) return sc;
  // Per cell, the majority value among the maps that hold the cell
  // (Boyer-Moore vote), then its exact count; a value held by over half of
  // all maps wins both.
  const auto nn = static_cast<std::size_t>(cells * cells);
  std::vector<const float*> cand(nn, nullptr);
  std::vector<int64_t> votes(nn, 0);
  std::vector<int32_t> touched;
  std::size_t total = 0;
  for (const auto& m : maps) {
    total += m.cells.size();
    for (std::size_t k = 0; k < m.cells.size(); ++k) {
      const auto c = static_cast<std::size_t>(m.cells[k]);
      const float* v = m.values.data() + k * static_cast<std::size_t>(C);
      if (!cand[c]) touched.push_back(m.cells[k]);
      if (votes[c] == 0) cand[c] = v, votes[c] = 1;
      else votes[c] += std::equal(v, v + C, cand[c]) ? 1 : -1;
    }
  }
  std::fill(votes.begin(), votes.end(), 0);
  for (const auto& m : maps)
    for (std::size_t k = 0; k < m.cells.size(); ++k) {
      const auto c = static_cast<std::size_t>(m.cells[k]);
      const float* v = m.values.data() + k * static_cast<std::size_t>(C);
      if (std::equal(v, v + C, cand[c])) ++votes[c];
    }
  std::sort(touched.begin(), touched.end());
  const auto half = static_cast<int64_t>(maps.size() / 2);
  std::size_t kept = 0;
  for (int32_t cell : touched) {
    const auto c = static_cast<std::size_t>(cell);
    if (votes[c] > half) {
      sc.cells.push_back(cell);
      sc.values.insert(sc.values.end(), cand[c], cand[c] + C);
      kept += static_cast<std::size_t>(votes[c]);
    }
  }
  // Worth it only if the maps' own cells shrink to well under half.
  if (2 * kept < total) sc = {};
  return sc;
}

std::shared_ptr<SparseMapPlan> build_sparse_plan(const SparseMapBatch& b, int64_t c_in, bool need_indices) {
  auto plan = std::make_shared<SparseMapPlan>();
  const int64_t n0 = b.cells, C = c_in;
  std::vector<int32_t> own(static_cast<std::size_t>(n0 * n0), -1), mark(static_cast<std::size_t>(n0 * n0), 0);

  // The input stage: slot 0 (empty map: nothing), the shared scene, the maps.
  std::vector<MapCells> maps;
  maps.reserve(static_cast<std::size_t>(b.n));
  for (int64_t k = 0; k < b.n; ++k) maps.push_back(cells_of(b, k, own));
  const Scene sc = shared_scene(maps, C, n0);
  const int64_t shared = sc.cells.empty() ? 1 : 2;
  plan->shared = shared;
  plan->maps = b.n;
  Stage st;
  st.n = n0;
  st.cells.resize(static_cast<std::size_t>(shared + b.n));
  std::vector<float> rows;
  if (shared == 2) {
    st.cells[1] = sc.cells;
    rows.insert(rows.end(), sc.values.begin(), sc.values.end());
  }
  {
    // Scene values by cell, to keep only the cells where a map differs.
    std::vector<int32_t>& sidx = own;
    for (std::size_t k = 0; k < sc.cells.size(); ++k) sidx[static_cast<std::size_t>(sc.cells[k])] = static_cast<int32_t>(k);
    std::vector<float> mine(static_cast<std::size_t>(C));
    for (int64_t m = 0; m < b.n; ++m) {
      auto& out = st.cells[static_cast<std::size_t>(shared + m)];
      const auto& mc = maps[static_cast<std::size_t>(m)];
      // Cells of the map that differ from the scene, then the scene's cells the map lacks (zero there).
      for (std::size_t k = 0; k < mc.cells.size(); ++k) {
        const int32_t cell = mc.cells[k];
        const float* v = mc.values.data() + k * static_cast<std::size_t>(C);
        const int32_t s = sidx[static_cast<std::size_t>(cell)];
        mark[static_cast<std::size_t>(cell)] = 1;
        if (s >= 0 && std::equal(v, v + C, sc.values.data() + static_cast<std::size_t>(s * C))) continue;
        out.push_back(cell);
        rows.insert(rows.end(), v, v + C);
      }
      for (std::size_t k = 0; k < sc.cells.size(); ++k)
        if (!mark[static_cast<std::size_t>(sc.cells[k])]) {
          out.push_back(sc.cells[k]);
          rows.insert(rows.end(), static_cast<std::size_t>(C), 0.0f);
        }
      for (int32_t cell : mc.cells) mark[static_cast<std::size_t>(cell)] = 0;
    }
    for (int32_t c : sc.cells) sidx[static_cast<std::size_t>(c)] = -1;
  }
  plan->in_rows = torch::from_blob(rows.data(), {static_cast<int64_t>(rows.size()) / C, C}, torch::kFloat32).clone();
  assign_rows(st, shared);

  const int64_t ch[4] = {C, 8, 12, 20};
  const std::size_t S = st.cells.size();
  // The dense evaluation's cost.
  for (int64_t layer = 0, n = n0; layer < 3; ++layer, n = (n + 1) / 2)
    plan->cost_dense += static_cast<double>(b.n * n * n * 49 * ch[layer] * ch[layer + 1]);
  // The windowed evaluation (network.cpp: the bounding window of every
  // map's cells, oneDNN convolutions) on the same batch, estimated the same
  // way; it wins when the maps' cells are few and close together (a compact
  // global scene), the sparse one when they are spread out.
  {
    int64_t r0 = n0, r1 = 0, c0 = n0, c1 = 0;
    const int64_t per = n0 * n0;
    for (const auto idx : b.index) {
      const int64_t rc = idx % per, r = rc / n0, c = rc % n0;
      r0 = std::min(r0, r), r1 = std::max(r1, r + 1), c0 = std::min(c0, c), c1 = std::max(c1, c + 1);
    }
    if (r1 <= r0) r0 = c0 = 0, r1 = c1 = 1;
    plan->win = {r0, c0, r1 - r0, c1 - c0};
    if (2 * (r1 - r0) * (c1 - c0) > per) {
      plan->cost_window = plan->cost_dense;
    } else {
      int64_t h = r1 - r0, w = c1 - c0, n = n0;
      for (int layer = 0; layer < 3; ++layer) {
        const int64_t hc = std::min(n, h + 8), wc = std::min(n, w + 8);
        plan->cost_window += static_cast<double>(b.n * hc * wc * 49 * ch[layer] * ch[layer + 1]);
        h = hc / 2 + 1, w = wc / 2 + 1, n = (n + 1) / 2;
      }
    }
  }
  const bool grad = torch::GradMode::is_enabled();
  const double factor = grad ? kWindowSpeedTrain : kWindowSpeed;
  // What the sparse evaluation must beat to be chosen (forward_sparse):
  // the windowed one, and in inference also the dense one whose first
  // layer comes from the non-zero cells (first_layer_scattered).
  const double to_beat = !grad && C <= 2
                             ? std::min(plan->cost_window,
                                        plan->cost_dense - static_cast<double>(b.n) * n0 * n0 * 49 * C * 8)
                             : plan->cost_window;

  // Pass 1: the active sets of every stage (cheap), then the choice of
  // method; pass 2: the index plans (only for the sparse evaluation).
  std::vector<Stage> ins, cvs;
  ins.push_back(std::move(st));
  for (int layer = 0; layer < 3; ++layer) {
    const Stage& in_st = ins.back();
    const int64_t n = in_st.n, no = (n + 1) / 2;
    auto& L = plan->layer[layer];
    // Convolution: active cells = the input's grown by 3 (+ the border for the empty map past layer 0).
    Stage cv;
    cv.n = n;
    cv.cells.resize(S);
    for (std::size_t s = 0; s < S; ++s) {
      auto& out = cv.cells[s];
      auto add = [&](int64_t cell) {
        if (!mark[static_cast<std::size_t>(cell)]) {
          mark[static_cast<std::size_t>(cell)] = 1;
          out.push_back(static_cast<int32_t>(cell));
        }
      };
      if (s == 0 && layer > 0)
        for (int64_t r = 0; r < n; ++r)
          for (int64_t c = 0; c < n; ++c)
            if (r < 3 || c < 3 || r >= n - 3 || c >= n - 3) add(r * n + c);
      for (int32_t cell : in_st.cells[s]) {
        const int64_t r = cell / n, c = cell % n;
        for (int64_t rr = std::max<int64_t>(0, r - 3); rr <= std::min(n - 1, r + 3); ++rr)
          for (int64_t cc = std::max<int64_t>(0, c - 3); cc <= std::min(n - 1, c + 3); ++cc) add(rr * n + cc);
      }
      if (need_indices) std::sort(out.begin(), out.end());
      for (int32_t cell : out) mark[static_cast<std::size_t>(cell)] = 0;
    }
    assign_rows(cv, shared);
    for (const auto& c : cv.cells) L.r_conv += static_cast<int64_t>(c.size());
    plan->cost_sparse += static_cast<double>(L.r_conv * 49 * ch[layer] * ch[layer + 1]);
    // Already dearer than the windowed evaluation: forward_sparse will not
    // use it, and the rest of the active sets would only confirm that.
    if (!need_indices && plan->cost_sparse * factor > to_beat) return plan;
    // Pool: output cells whose 3x3 window (input rows 2i-1 .. 2i+1) meets a conv active cell.
    Stage pl;
    pl.n = no;
    pl.cells.resize(S);
    for (std::size_t s = 0; s < S; ++s) {
      auto& out = pl.cells[s];
      for (int32_t cell : cv.cells[s]) {
        const int64_t r = cell / n, c = cell % n;
        for (int64_t i = r / 2; i <= std::min(no - 1, (r + 1) / 2); ++i)
          for (int64_t j = c / 2; j <= std::min(no - 1, (c + 1) / 2); ++j) {
            auto& m = mark[static_cast<std::size_t>(i * no + j)];
            if (!m) {
              m = 1;
              out.push_back(static_cast<int32_t>(i * no + j));
            }
          }
      }
      if (need_indices) std::sort(out.begin(), out.end());
      for (int32_t cell : out) mark[static_cast<std::size_t>(cell)] = 0;
    }
    for (const auto& c : pl.cells) L.r_pool += static_cast<int64_t>(c.size());
    assign_rows(pl, shared);
    cvs.push_back(std::move(cv));
    ins.push_back(std::move(pl));
  }
  // Indices only when the sparse evaluation will be used (forward_sparse's choice).
  if (!need_indices && plan->cost_sparse * factor > to_beat) return plan;
  if (!need_indices) {
    // Pass 1 left the cells unsorted (the costs need only their counts).
    for (std::size_t l = 0; l < cvs.size(); ++l) {
      for (auto* st : {&cvs[l], &ins[l + 1]}) {
        for (auto& c : st->cells) std::sort(c.begin(), c.end());
        assign_rows(*st, shared);
      }
    }
  }
  plan->indexed = true;
  for (int layer = 0; layer < 3; ++layer) {
    auto& L = plan->layer[layer];
    const Stage& in_st = ins[static_cast<std::size_t>(layer)];
    const Stage& cv = cvs[static_cast<std::size_t>(layer)];
    const Stage& pl = ins[static_cast<std::size_t>(layer + 1)];
    const int64_t n = in_st.n, no = pl.n;
    std::vector<int64_t> idx;
    idx.reserve(static_cast<std::size_t>(L.r_conv * 49));
    Lookup in{in_st, shared, own};
    for (std::size_t s = 0; s < S; ++s) {
      in.set(s);
      for (int32_t cell : cv.cells[s]) {
        const int64_t r = cell / n, c = cell % n;
        for (int64_t dr = -3; dr <= 3; ++dr)
          for (int64_t dc = -3; dc <= 3; ++dc) {
            const int64_t rr = r + dr, cc = c + dc;
            idx.push_back(rr < 0 || cc < 0 || rr >= n || cc >= n ? kPad : in.row(rr * n + cc));
          }
      }
      in.clear();
    }
    L.conv_idx = to_tensor(idx);
    idx.clear();
    Lookup cl{cv, shared, own};
    for (std::size_t s = 0; s < S; ++s) {
      cl.set(s);
      for (int32_t cell : pl.cells[s]) {
        const int64_t i = cell / no, j = cell % no;
        for (int64_t r = 2 * i - 1; r <= 2 * i + 1; ++r)
          for (int64_t c = 2 * j - 1; c <= 2 * j + 1; ++c)
            idx.push_back(r < 0 || c < 0 || r >= n || c >= n ? kPad : cl.row(r * n + c));
      }
      cl.clear();
    }
    L.pool_idx = to_tensor(idx);
  }
  const Stage& fin = ins.back();
  // FC: per final active row, the base row and the 20 weight columns.
  const int64_t n3 = fin.n, C3 = ch[3];
  plan->n3 = n3;
  std::vector<int64_t> base, fidx, off;
  for (std::size_t s = 0; s < S; ++s) {
    off.push_back(static_cast<int64_t>(fidx.size()));
    // The base of slot s: the previous shared slot's rows (the plane for slot 0).
    for (int32_t cell : fin.cells[s]) {
      const auto i = static_cast<std::size_t>(cell);
      const int64_t s_base = std::min<int64_t>(static_cast<int64_t>(s), shared) - 1;
      base.push_back(s_base < 0 ? kConst : fin.resolved[static_cast<std::size_t>(s_base)][i]);
      for (int64_t c = 0; c < C3; ++c) fidx.push_back(c * n3 * n3 + cell);
    }
  }
  {
    std::vector<int32_t> pos(static_cast<std::size_t>(n3 * n3), -1), uni;
    for (std::size_t s = 0; s < S; ++s)
      for (int32_t cell : fin.cells[s])
        if (pos[static_cast<std::size_t>(cell)] < 0) pos[static_cast<std::size_t>(cell)] = 0, uni.push_back(cell);
    std::sort(uni.begin(), uni.end());
    for (std::size_t k = 0; k < uni.size(); ++k) pos[static_cast<std::size_t>(uni[k])] = static_cast<int32_t>(k);
    const auto U = static_cast<int64_t>(uni.size());
    std::vector<int64_t> sc_idx, cols;
    for (std::size_t s = 0; s < S; ++s)
      for (int32_t cell : fin.cells[s])
        for (int64_t c = 0; c < C3; ++c)
          sc_idx.push_back((static_cast<int64_t>(s) * U + pos[static_cast<std::size_t>(cell)]) * C3 + c);
    for (int32_t cell : uni)
      for (int64_t c = 0; c < C3; ++c) cols.push_back(c * n3 * n3 + cell);
    plan->fc_scatter = to_tensor(sc_idx);
    plan->fc_cols = to_tensor(cols);
    plan->fc_union = U;
  }
  plan->base_rows = to_tensor(base);
  plan->fc_idx = to_tensor(fidx);
  plan->fc_off = to_tensor(off);
  if (std::getenv("MNAV_MAPCNN_DEBUG")) {
    std::fprintf(stderr, "sparse plan: %lld maps, shared %lld, in rows %lld", static_cast<long long>(b.n),
                 static_cast<long long>(shared), static_cast<long long>(plan->in_rows.size(0)));
    for (const auto& L : plan->layer)
      std::fprintf(stderr, " | conv %lld pool %lld", static_cast<long long>(L.r_conv), static_cast<long long>(L.r_pool));
    std::fprintf(stderr, " | cost %.3g, window %.3g, dense %.3g\n", plan->cost_sparse, plan->cost_window, plan->cost_dense);
  }
  return plan;
}

}  // namespace

torch::Tensor MapBranchImpl::forward_sparse(const SparseMapBatch& b, bool allow_dense) {
  const int64_t C0 = conv1->options.in_channels();
  TORCH_CHECK(b.cells == cells, "map branch: batch of ", b.cells, " cells for a ", cells, "-cell network");
  if (!b.plan && allow_dense && torch::GradMode::is_enabled()) {
    // Training on maps spread over most of the map (the compact maps): the
    // sparse backward cannot win (kWindowSpeedTrain), skip the plan.
    int64_t r0 = cells, r1 = 0, c0 = cells, c1 = 0;
    const int64_t per = int64_t{cells} * cells;
    for (const auto idx : b.index) {
      const int64_t rc = idx % per, r = rc / cells, c = rc % cells;
      r0 = std::min(r0, r), r1 = std::max(r1, r + 1), c0 = std::min(c0, c), c1 = std::max(c1, c + 1);
    }
    if (2 * (r1 - r0) * (c1 - c0) > per) return forward(b.dense());
  }
  if (!b.plan) b.plan = build_sparse_plan(b, C0, !allow_dense);
  if (allow_dense) {
    // The cheapest exact evaluation by estimated multiply-adds, weighted by
    // each method's measured speed (BENCHMARKS.md, "Map branch"): the
    // windowed / dense one runs oneDNN's direct convolutions, kWindowSpeed
    // times faster per multiply-add than the gathers + GEMM (forward), and
    // kWindowSpeedTrain times with the backward pass.
    const bool grad = torch::GradMode::is_enabled();
    const SparseMapPlan& P = *b.plan;
    const double sparse = P.cost_sparse * (grad ? kWindowSpeedTrain : kWindowSpeed);
    // In inference the dense evaluation computes its first layer from the
    // non-zero cells (first_layer_scattered), at almost no cost.
    const bool scattered = !grad && C0 <= 2;
    const double dense = scattered ? P.cost_dense - static_cast<double>(b.n) * cells * cells * 49 * C0 * 8 : P.cost_dense;
    if (sparse > (scattered ? std::min(P.cost_window, dense) : P.cost_window)) {
      if (P.cost_window >= dense) return forward(b.dense());
      return forward(b.crop(P.win[0], P.win[1], P.win[2], P.win[3]));
    }
  }
  if (!b.plan->indexed) b.plan = build_sparse_plan(b, C0, true);
  const SparseMapPlan& Q = *b.plan;
  namespace F = torch::nn::functional;
  torch::Tensor u = torch::zeros({C0});
  torch::Tensor x = torch::cat({torch::zeros({2, C0}), Q.in_rows});  // rows: plane, padding, active
  torch::nn::Conv2d convs[3] = {conv1, conv2, conv3};
  for (int layer = 0; layer < 3; ++layer) {
    const auto& L = Q.layer[layer];
    const auto& w = convs[layer]->weight;  // [Co, Ci, 7, 7]
    const auto& bias = convs[layer]->bias;
    const int64_t co = w.size(0), ci = w.size(1);
    torch::Tensor zc;  // the plane's value
    {
      const auto lock = blas_lock();
      zc = torch::relu(bias + torch::mv(w.sum({2, 3}), u));
    }
    std::vector<torch::Tensor> parts{zc.view({1, co}), torch::full({1, co}, -INFINITY)};
    if (L.r_conv > 0) {
      const auto wm = w.permute({0, 2, 3, 1}).reshape({co, 49 * ci});
      const auto patches = rows_of(x, L.conv_idx).view({L.r_conv, 49 * ci});
      parts.push_back(torch::relu(locked_linear(patches, wm, bias)));
    }
    const auto z = torch::cat(parts);
    std::vector<torch::Tensor> next{zc.view({1, co}), torch::zeros({1, co})};
    if (L.r_pool > 0) next.push_back(std::get<0>(rows_of(z, L.pool_idx).view({L.r_pool, 9, co}).max(1)));
    x = torch::cat(next);
    u = zc;
  }
  const auto& W = fc->weight;  // [128, 20 * n3 * n3]
  const int64_t out = W.size(0), C3 = u.size(0), n3 = Q.n3;
  torch::Tensor common;  // FC(plane)
  {
    const auto lock = blas_lock();
    common = fc->bias + torch::mv(W.view({out, C3, n3 * n3}).sum(2), u);
  }
  const int64_t S = Q.shared + Q.maps;
  torch::Tensor bags;
  const int64_t rows = x.size(0) - 2;
  if (rows > 0) {
    const auto delta = x.narrow(0, 2, rows) - rows_of(x, Q.base_rows);
    torch::Tensor wt;
    if (torch::GradMode::is_enabled()) {
      const int64_t width = Q.fc_union * C3;
      const auto a = torch::zeros({S * width}).scatter(0, Q.fc_scatter, delta.reshape({-1})).view({S, width});
      const auto cols = rows_of(W.t(), Q.fc_cols);
      const auto lock = blas_lock();
      bags = torch::mm(a, cols);
    } else {
      wt = fc_transposed();
      bags = std::get<0>(torch::embedding_bag(wt, Q.fc_idx, Q.fc_off, false, 0, false, delta.reshape({-1})));
    }
  } else {
    bags = torch::zeros({S, out});
  }
  auto base = common + bags[0];
  for (int64_t s = 1; s < Q.shared; ++s) base = base + bags[s];
  return torch::relu(base + bags.narrow(0, Q.shared, Q.maps));
}

const torch::Tensor& MapBranchImpl::fc_transposed() {
  const auto& W = fc->weight;
  const int64_t version = W._version();
  if (!fc_t_.defined() || fc_t_version_ != version || fc_t_src_ != W.data_ptr()) {
    fc_t_ = W.t().contiguous();
    fc_t_version_ = version;
    fc_t_src_ = W.data_ptr();
  }
  return fc_t_;
}

void MapBranchImpl::prepare() {
  torch::NoGradGuard ng;
  background();
  fc_transposed();
}

torch::Tensor SparseMapBatch::crop_tensor(int64_t r0, int64_t c0, int64_t h, int64_t w) const {
  auto t = torch::zeros({n, channels, h, w});
  float* d = t.data_ptr<float>();
  const int64_t per = int64_t{cells} * cells;
  for (int64_t k = 0; k < n; ++k)
    for (int64_t e = begin[static_cast<std::size_t>(k)]; e < begin[static_cast<std::size_t>(k + 1)]; ++e) {
      const int64_t idx = index[static_cast<std::size_t>(e)], ch = idx / per, rc = idx % per;
      const int64_t r = rc / cells - r0, c = rc % cells - c0;
      if (r >= 0 && c >= 0 && r < h && c < w) d[((k * channels + ch) * h + r) * w + c] = value[static_cast<std::size_t>(e)];
    }
  return t;
}

MapWindow SparseMapBatch::crop(int64_t r0, int64_t c0, int64_t h, int64_t w) const {
  return {crop_tensor(r0, c0, h, w), r0, c0, nullptr};
}

int sparse_plan_levels(const SparseMapBatch& b) { return b.plan ? static_cast<int>(b.plan->shared) : 0; }

}  // namespace mnav::policies
