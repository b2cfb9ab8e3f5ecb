#include "cfdtiles/isosurface/cube_cases.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace cfdtiles::iso {
namespace {

// The two axes other than a, lower first.
std::array<int, 2> other_axes(int a) {
  if (a == 0) return {1, 2};
  if (a == 1) return {0, 2};
  return {0, 1};
}

int bit(int corner, int axis) { return (corner >> axis) & 1; }

// Whether cube edges a and b lie on one face of the cube (all four corners share a bit).
bool on_one_face(int a, int b) {
  const auto ca = edge_corners(a), cb = edge_corners(b);
  const int all = ca[0] & ca[1] & cb[0] & cb[1], none = ~(ca[0] | ca[1] | cb[0] | cb[1]) & 7;
  return (all | none) != 0;
}

int edge_between(int c0, int c1) {
  const int d = c0 ^ c1;
  const int a = d == 1 ? 0 : d == 2 ? 1 : 2;
  const int lower = c0 & c1;
  const auto o = other_axes(a);
  return a * 4 + bit(lower, o[0]) + 2 * bit(lower, o[1]);
}

CubeCase make_case(int high_bits) {
  auto high = [&](int corner) { return (high_bits >> corner) & 1; };
  std::array<int, 12> next;
  next.fill(-1);
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b x e_c = e_a
    for (int s = 0; s < 2; ++s) {
      // The face's corners counter-clockwise seen from outside (outward normal (2s-1) e_a).
      static constexpr int kPlus[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      static constexpr int kMinus[4][2] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
      const auto& order = s == 1 ? kPlus : kMinus;
      std::array<int, 4> q{};
      for (int i = 0; i < 4; ++i) q[i] = (s << a) | (order[i][0] << b) | (order[i][1] << c);
      for (int i = 0; i < 4; ++i) {
        if (high(q[i]) || !high(q[(i + 1) % 4])) continue;  // not a low-to-high crossing
        int j = (i + 1) % 4;
        while (high(q[j]) == high(q[(j + 1) % 4])) j = (j + 1) % 4;
        int& follower = next[edge_between(q[i], q[(i + 1) % 4])];
        if (follower != -1) throw std::logic_error("cube case table: an edge starts two segments");
        follower = edge_between(q[j], q[(j + 1) % 4]);
      }
    }
  }
  CubeCase out;
  std::array<bool, 12> seen{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] < 0 || seen[start]) continue;
    std::vector<int> loop;
    for (int e = start; !seen[e]; e = next[e]) {
      seen[e] = true;
      loop.push_back(e);
      if (next[e] < 0) throw std::logic_error("cube case table: an open contour");
    }
    // The fan starts where none of its diagonals lies on a cube face: such a diagonal would
    // be drawn by the neighbour cube too (it sees the same face), and the two pairs of
    // triangles would share it four times. Every loop of the 256 cases has such a start.
    const size_t len = loop.size();
    size_t hub = 0;
    for (; hub < len; ++hub) {
      bool inside = true;
      for (size_t i = 2; i + 1 < len && inside; ++i) inside = !on_one_face(loop[hub], loop[(hub + i) % len]);
      if (inside) break;
    }
    if (hub == len) throw std::logic_error("cube case table: a loop without an inner fan");
    std::rotate(loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(hub), loop.end());
    // The segments leave the high corners on their right seen from outside, so the loop
    // turns clockwise seen from the high side: reversed, the fan's front faces them.
    for (size_t i = 1; i + 1 < len; ++i) {
      if (out.triangles == kMaxCaseTriangles) throw std::logic_error("cube case table: too many triangles");
      out.edges[out.triangles++] = {static_cast<uint8_t>(loop[0]), static_cast<uint8_t>(loop[i + 1]),
                                    static_cast<uint8_t>(loop[i])};
    }
  }
  return out;
}

}  // namespace

const std::array<CubeCase, 256>& cube_cases() {
  static const std::array<CubeCase, 256> table = [] {
    std::array<CubeCase, 256> t{};
    for (int m = 0; m < 256; ++m) t[static_cast<size_t>(m)] = make_case(m);
    return t;
  }();
  return table;
}

std::array<int, 2> edge_corners(int edge) {
  const int a = edge / 4, r = edge % 4;
  const auto o = other_axes(a);
  const int lower = ((r & 1) << o[0]) | ((r >> 1) << o[1]);
  return {lower, lower | (1 << a)};
}

}  // namespace cfdtiles::iso
