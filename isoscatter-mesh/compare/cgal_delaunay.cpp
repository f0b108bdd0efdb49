// CGAL side of the Delaunay3 comparison (see README.md).
//
// Reads the point sets written by the Rust program (src/main.rs documents the format) and times
// CGAL::Delaunay_triangulation_3 with the Epick kernel on each group, in thread CPU time
// (clock_gettime(CLOCK_THREAD_CPUTIME_ID)), with the same repetitions as the Rust side:
//   cgal-range: T.insert(begin, end)  (CGAL spatially sorts the range first)
//   cgal-1by1:  T.insert(p, hint) in input order, hint = the last inserted vertex's cell
//               (only for sets of at most 300 points)
// A fresh triangulation per set. Prints per group and mode:
//   <mode> <group> <n> <sets timed> <us per set> <sets/s> <finite cells per set> <mismatches>
// where <mismatches> counts the distinct sets whose finite cell count differs from ours.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <time.h>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Delaunay_triangulation_3<K> DT;
typedef K::Point_3 Point;

static double thread_cpu_ns() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static uint32_t get_u32(FILE* f) {
  uint32_t x;
  if (fread(&x, 4, 1, f) != 1) { fprintf(stderr, "short file\n"); exit(1); }
  return x;
}

struct Group {
  std::string name;
  uint32_t reps, n;
  std::vector<std::vector<Point>> sets;
  std::vector<uint32_t> ours;  // our finite tet count per set
};

static std::size_t tri_range(const std::vector<Point>& s) {
  DT t;
  t.insert(s.begin(), s.end());
  return t.number_of_finite_cells();
}

static std::size_t tri_1by1(const std::vector<Point>& s) {
  DT t;
  DT::Vertex_handle v;
  for (const Point& p : s) {
    v = (v == DT::Vertex_handle()) ? t.insert(p) : t.insert(p, v->cell());
  }
  return t.number_of_finite_cells();
}

template <class F>
static void run(const char* mode, const Group& g, F tri) {
  std::size_t mism = 0;
  for (std::size_t i = 0; i < g.sets.size(); ++i)  // untimed warm-up and check
    if (tri(g.sets[i]) != g.ours[i]) ++mism;
  std::size_t sum = 0;
  double t0 = thread_cpu_ns();
  for (uint32_t r = 0; r < g.reps; ++r) sum += tri(g.sets[r % g.sets.size()]);
  double us = (thread_cpu_ns() - t0) / 1e3 / g.reps;
  printf("%s %s %u %u %.3f %.1f %.1f %zu\n", mode, g.name.c_str(), g.n, g.reps, us, 1e6 / us,
         double(sum) / g.reps, mism);
  fflush(stdout);
}

int main(int argc, char** argv) {
  if (argc < 2) { fprintf(stderr, "usage: cgal_delaunay <points.bin>\n"); return 2; }
  FILE* f = fopen(argv[1], "rb");
  if (!f) { perror(argv[1]); return 1; }
  uint32_t ng = get_u32(f);
  std::vector<Group> groups(ng);
  for (Group& g : groups) {
    uint32_t len = get_u32(f);
    g.name.resize(len);
    if (fread(&g.name[0], 1, len, f) != len) { fprintf(stderr, "short file\n"); return 1; }
    g.reps = get_u32(f);
    uint32_t nsets = get_u32(f);
    g.n = get_u32(f);
    g.sets.resize(nsets);
    for (auto& s : g.sets) {
      g.ours.push_back(get_u32(f));
      std::vector<double> c(3 * std::size_t(g.n));
      if (fread(c.data(), 8, c.size(), f) != c.size()) { fprintf(stderr, "short file\n"); return 1; }
      s.reserve(g.n);
      for (std::size_t i = 0; i < g.n; ++i) s.emplace_back(c[3 * i], c[3 * i + 1], c[3 * i + 2]);
    }
  }
  fclose(f);
  for (const Group& g : groups) {
    run("cgal-range", g, tri_range);
    if (g.n <= 300) run("cgal-1by1", g, tri_1by1);
  }
  return 0;
}
