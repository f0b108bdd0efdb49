//! The incremental construction: initial simplex, point location, cavity, re-triangulation.

use super::predicates::{
    collinear, coordinate_in_range, insphere, insphere_in_range, orient, orient_in_range,
};
use super::{order, Boundary, Delaunay3, DelaunayError, Slot, Tet, DEAD, INF, MAX_POINTS};
use isoscatter_core::{Degeneracy, Point3};

/// For a new tetrahedron with the new point in slot `i`, the face opposite slot `k` holds the
/// new point and the edge of the two remaining slots `OTHER[i][k]`.
const OTHER: [[(usize, usize); 4]; 4] = [
    [(0, 0), (2, 3), (1, 3), (1, 2)],
    [(2, 3), (0, 0), (0, 3), (0, 2)],
    [(1, 3), (0, 3), (0, 0), (0, 1)],
    [(1, 2), (0, 2), (0, 1), (0, 0)],
];

/// Where point location ended.
enum Located {
    /// In the closure of this finite tetrahedron, not at a vertex.
    Inside(u32),
    /// Strictly beyond the hull triangle of this infinite tetrahedron.
    Outside(u32),
    /// Equal to this vertex.
    Duplicate(u32),
}

#[inline]
fn slot_of_inf(v: &[u32; 4]) -> Option<usize> {
    v.iter().position(|&x| x == INF)
}

#[inline]
fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    (lo as u64) << 32 | hi as u64
}

#[inline]
fn hash(key: u64) -> usize {
    (key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as usize
}

impl Delaunay3 {
    /// [`orient`] of four points, filtered when the input allows it.
    #[inline(always)]
    fn o4(&self, w: &[[f64; 3]; 4]) -> f64 {
        if self.in_range {
            orient_in_range(&w[0], &w[1], &w[2], &w[3])
        } else {
            orient(&w[0], &w[1], &w[2], &w[3])
        }
    }

    /// [`insphere`] of `q` and `p`, filtered when the input allows it.
    #[inline(always)]
    fn is5(&self, q: &[[f64; 3]; 4], p: &[f64; 3]) -> f64 {
        if self.in_range {
            insphere_in_range(&q[0], &q[1], &q[2], &q[3], p)
        } else {
            insphere(&q[0], &q[1], &q[2], &q[3], p)
        }
    }

    #[inline]
    fn xy(&self, v: u32) -> &[f64; 3] {
        &self.verts[v as usize]
    }

    /// The coordinates of the four (finite) vertices `v`.
    #[inline(always)]
    fn coords(&self, v: &[u32; 4]) -> [[f64; 3]; 4] {
        [
            *self.xy(v[0]),
            *self.xy(v[1]),
            *self.xy(v[2]),
            *self.xy(v[3]),
        ]
    }

    #[inline]
    fn next_random(&mut self) -> u32 {
        // xorshift32: deterministic, reset at every call of `build`.
        let mut x = self.rng;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.rng = x;
        x
    }

    fn alloc(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            t
        } else {
            self.tets.push(Tet::default());
            self.mark.push(0);
            (self.tets.len() - 1) as u32
        }
    }

    fn new_vertex(&mut self, p: [f64; 3], input: usize) -> u32 {
        let id = self.verts.len() as u32;
        self.verts.push(p);
        self.vert_input.push(input as u32);
        self.input_vertex[input] = id;
        id
    }

    /// Advances the stamps by one insertion; on wrap-around every stamp is reset.
    fn next_epoch(&mut self) {
        if self.epoch >= u32::MAX - 4 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.table.iter_mut().for_each(|s| s.stamp = 0);
            self.epoch = 2;
        } else {
            self.epoch += 2;
        }
    }

    pub(super) fn build(&mut self, points: &[Point3]) -> Result<(), DelaunayError> {
        let mut order = std::mem::take(&mut self.order);
        let r = self.build_in(points, &mut order);
        self.order = order;
        r
    }

    fn build_in(&mut self, points: &[Point3], order: &mut Vec<u32>) -> Result<(), DelaunayError> {
        let n = points.len();
        if n > MAX_POINTS {
            return Err(DelaunayError::TooManyPoints(n));
        }
        if let Some(index) = points
            .iter()
            .position(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()))
        {
            return Err(DelaunayError::NonFinite { index });
        }
        self.in_range = points.iter().all(|p| {
            coordinate_in_range(p.x) && coordinate_in_range(p.y) && coordinate_in_range(p.z)
        });
        self.verts.clear();
        self.vert_input.clear();
        self.input_vertex.clear();
        self.input_vertex.resize(n, u32::MAX);
        self.tets.clear();
        self.mark.clear();
        self.free.clear();
        self.out.clear();
        self.n_input = n;
        self.rng = 0x2545_f491;
        // Scratch space in proportion to the set, so that degenerate data (large cavities)
        // after a warm-up on random data does not allocate either.
        for v in [&mut self.stack, &mut self.cavity] {
            v.reserve((n + 64).saturating_sub(v.len()));
        }
        self.boundary
            .reserve((2 * n + 64).saturating_sub(self.boundary.len()));
        if n >= self.spatial_sort_threshold {
            order::brio(points, order, &mut self.keys);
        } else {
            order.clear();
            order.extend(0..n as u32);
        }
        // Coordinates with -0.0 turned into 0.0, so that exact equality is bitwise-safe.
        let at = |k: usize| -> [f64; 3] {
            let p = &points[order[k] as usize];
            [p.x + 0.0, p.y + 0.0, p.z + 0.0]
        };
        // The initial simplex: the first four affinely independent points in insertion order.
        if n == 0 {
            return Err(DelaunayError::NotThreeDimensional(Degeneracy::Coincident));
        }
        let a = at(0);
        let kb = (1..n)
            .find(|&k| at(k) != a)
            .ok_or(DelaunayError::NotThreeDimensional(Degeneracy::Coincident))?;
        let b = at(kb);
        let kc = (kb + 1..n)
            .find(|&k| !collinear(&a, &b, &at(k)))
            .ok_or(DelaunayError::NotThreeDimensional(Degeneracy::Collinear))?;
        let c = at(kc);
        let kd = (kc + 1..n)
            .find(|&k| orient(&a, &b, &c, &at(k)) != 0.0)
            .ok_or(DelaunayError::NotThreeDimensional(Degeneracy::Coplanar))?;
        let d = at(kd);
        let first = [0, kb, kc, kd];
        let mut ids = [0u32; 4];
        for (s, &k) in first.iter().enumerate() {
            ids[s] = self.new_vertex(at(k), order[k] as usize);
        }
        if orient(&a, &b, &c, &d) < 0.0 {
            ids.swap(0, 1);
        }
        self.init_simplex(ids);
        for k in 1..n {
            if k == kb || k == kc || k == kd {
                continue;
            }
            let p = at(k);
            let input = order[k] as usize;
            self.insert(p, input)?;
        }
        // The finite tetrahedra, in record order, as input indices.
        let (tets, vin, out) = (&self.tets, &self.vert_input, &mut self.out);
        out.extend(
            tets.iter()
                .filter(|t| t.v[0] != DEAD && !t.v.contains(&INF))
                .map(|t| t.v.map(|v| vin[v as usize])),
        );
        Ok(())
    }

    /// The finite tetrahedron `ids` (positively oriented) and its four infinite neighbours.
    fn init_simplex(&mut self, ids: [u32; 4]) {
        let t0 = self.alloc();
        self.tets[t0 as usize].v = ids;
        let mut inf = [0u32; 4];
        for i in 0..4 {
            let t = self.alloc();
            let mut v = ids;
            v[i] = INF;
            // INF lies on the other side of face i than ids[i]: swap two other slots.
            let (x, y) = OTHER[i][(i + 1) % 4];
            v.swap(x, y);
            self.tets[t as usize].v = v;
            inf[i] = t;
        }
        // Adjacency by brute force over the five records.
        let all = [t0, inf[0], inf[1], inf[2], inf[3]];
        for &s in &all {
            for &u in &all {
                if s == u {
                    continue;
                }
                for i in 0..4 {
                    let vs = self.tets[s as usize].v;
                    let face = [vs[(i + 1) % 4], vs[(i + 2) % 4], vs[(i + 3) % 4]];
                    let vu = self.tets[u as usize].v;
                    if face.iter().all(|x| vu.contains(x)) {
                        let j = (0..4).find(|&k| !face.contains(&vu[k])).unwrap_or(0);
                        self.tets[s as usize].n[i] = u << 2 | j as u32;
                    }
                }
            }
        }
        self.hint = t0;
    }

    /// Exact point location by a remembering stochastic walk from the hint.
    fn locate(&mut self, p: &[f64; 3]) -> Located {
        let mut t = self.hint;
        if let Some(k) = slot_of_inf(&self.tets[t as usize].v) {
            t = self.tets[t as usize].n[k] >> 2;
        }
        let mut prev = u32::MAX;
        let limit = self.tets.len() + 64;
        let mut steps = 0usize;
        'walk: loop {
            let tv = self.tets[t as usize].v;
            if tv.contains(&INF) {
                return Located::Outside(t);
            }
            let q = self.coords(&tv);
            let start = (self.next_random() >> 7) as usize;
            for kk in 0..4 {
                let i = (start + kk) & 3;
                let u = self.tets[t as usize].n[i] >> 2;
                if u == prev {
                    continue;
                }
                let mut w = q;
                w[i] = *p;
                if self.o4(&w) < 0.0 {
                    prev = t;
                    t = u;
                    steps += 1;
                    if steps > limit {
                        return self.locate_by_scan(p);
                    }
                    continue 'walk;
                }
            }
            for i in 0..4 {
                if q[i] == *p {
                    return Located::Duplicate(tv[i]);
                }
            }
            return Located::Inside(t);
        }
    }

    /// Point location by a scan of every tetrahedron (the walk's safety net).
    fn locate_by_scan(&self, p: &[f64; 3]) -> Located {
        let mut outside = None;
        for (t, tet) in self.tets.iter().enumerate() {
            if tet.v[0] == DEAD {
                continue;
            }
            if let Some(k) = slot_of_inf(&tet.v) {
                if outside.is_none() {
                    let mut w = tet.v.map(|v| if v == INF { *p } else { *self.xy(v) });
                    w[k] = *p;
                    if orient(&w[0], &w[1], &w[2], &w[3]) > 0.0 {
                        outside = Some(t as u32);
                    }
                }
                continue;
            }
            let q = tet.v.map(|v| *self.xy(v));
            let inside = (0..4).all(|i| {
                let mut w = q;
                w[i] = *p;
                orient(&w[0], &w[1], &w[2], &w[3]) >= 0.0
            });
            if inside {
                if let Some(i) = (0..4).find(|&i| q[i] == *p) {
                    return Located::Duplicate(tet.v[i]);
                }
                return Located::Inside(t as u32);
            }
        }
        match outside {
            Some(t) => Located::Outside(t),
            // Unreachable on a valid tetrahedrization; the caller turns it into an error.
            None => Located::Duplicate(u32::MAX),
        }
    }

    /// Whether tetrahedron `u` is in conflict with `p` (the rules of the module docs). Marks
    /// it, and pushes it on the cavity if so; may do the same for the tetrahedron behind a hull
    /// triangle coplanar with `p`.
    #[inline]
    fn conflict(&mut self, u: u32, p: &[f64; 3]) -> bool {
        let (ein, eout) = (self.epoch, self.epoch + 1);
        let tv = self.tets[u as usize].v;
        let c = match slot_of_inf(&tv) {
            None => {
                let q = self.coords(&tv);
                self.is5(&q, p) > 0.0
            }
            Some(k) => {
                let mut w = [*p; 4];
                for i in 0..4 {
                    if i != k {
                        w[i] = *self.xy(tv[i]);
                    }
                }
                let o = self.o4(&w);
                if o > 0.0 {
                    true
                } else if o < 0.0 {
                    false
                } else {
                    let b = self.tets[u as usize].n[k] >> 2;
                    let m = self.mark[b as usize];
                    if m == ein {
                        true
                    } else if m == eout {
                        false
                    } else {
                        self.conflict(b, p)
                    }
                }
            }
        };
        self.mark[u as usize] = if c { ein } else { eout };
        if c {
            self.stack.push(u);
            self.cavity.push(u);
        }
        c
    }

    /// Inserts point `p` (input index `input`).
    fn insert(&mut self, p: [f64; 3], input: usize) -> Result<(), DelaunayError> {
        let start = match self.locate(&p) {
            Located::Duplicate(u32::MAX) => {
                return Err(DelaunayError::Internal("point location failed"))
            }
            Located::Duplicate(v) => {
                self.input_vertex[input] = v;
                let first = &mut self.vert_input[v as usize];
                *first = (*first).min(input as u32);
                return Ok(());
            }
            Located::Inside(t) | Located::Outside(t) => t,
        };
        let vid = self.new_vertex(p, input);
        self.next_epoch();
        let (ein, eout) = (self.epoch, self.epoch + 1);
        self.stack.clear();
        self.cavity.clear();
        self.boundary.clear();
        self.mark[start as usize] = ein;
        self.stack.push(start);
        self.cavity.push(start);
        while let Some(t) = self.stack.pop() {
            for i in 0..4 {
                let nb = self.tets[t as usize].n[i];
                let u = nb >> 2;
                let m = self.mark[u as usize];
                if m == ein || (m != eout && self.conflict(u, &p)) {
                    continue;
                }
                let mut v = self.tets[t as usize].v;
                v[i] = vid;
                self.boundary.push(Boundary {
                    v,
                    i: i as u32,
                    out: nb,
                });
            }
        }
        if self.tets.len() + self.boundary.len() >= 1 << 30 {
            return Err(DelaunayError::TooManyTetrahedra);
        }
        // Delete the cavity, then fill it with the new tetrahedra.
        for k in 0..self.cavity.len() {
            let t = self.cavity[k];
            self.tets[t as usize].v[0] = DEAD;
            self.free.push(t);
        }
        let cap = (4 * self.boundary.len()).next_power_of_two().max(64);
        if self.table.len() < cap {
            self.table.resize(cap, Slot::default());
        }
        let mask = cap - 1;
        let mut last = 0;
        for k in 0..self.boundary.len() {
            let b = self.boundary[k];
            let t = self.alloc();
            let i = b.i as usize;
            let (u, j) = (b.out >> 2, b.out & 3);
            self.tets[t as usize] = Tet { v: b.v, n: [0; 4] };
            self.tets[t as usize].n[i] = b.out;
            self.tets[u as usize].n[j as usize] = t << 2 | b.i;
            for f in 0..4 {
                if f == i {
                    continue;
                }
                let (x, y) = OTHER[i][f];
                let key = edge_key(b.v[x], b.v[y]);
                let me = t << 2 | f as u32;
                let mut h = hash(key) & mask;
                loop {
                    let s = self.table[h];
                    if s.stamp != ein {
                        self.table[h] = Slot {
                            key,
                            face: me,
                            stamp: ein,
                        };
                        break;
                    }
                    if s.key == key {
                        let (o, of) = (s.face >> 2, s.face & 3);
                        self.tets[t as usize].n[f] = s.face;
                        self.tets[o as usize].n[of as usize] = me;
                        break;
                    }
                    h = (h + 1) & mask;
                }
            }
            last = t;
        }
        self.hint = last;
        Ok(())
    }
}
