//! Neighbour search: a cell grid with a counting sort, a Verlet candidate
//! list (cut-off re_max + skin, rebuilt when two particles may have moved
//! apart by the skin) and the pair cache that holds, for the current positions,
//! every pair inside the largest effective radius with its displacement and
//! its weights.
//!
//! Candidate rows are sorted by particle index, so the summation order of
//! every operator depends only on the particle order, never on when the list
//! was rebuilt: runs are reproducible across rebuild schedules and resumes.

use crate::choice::{Choice, ChoiceInfo, Param, Range};
use crate::kernel::Kernel;
use crate::math::{Real, Vector};
use serde::{Deserialize, Serialize};

/// Neighbour search settings (`[neighbours]` of a variant; cost only).
/// Results do not depend on the skin at all (the re-sort uses cells of a
/// fixed size); `sort_every` changes the order of particles in memory, so
/// sums' round-off.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct NeighbourConfig {
    /// Verlet skin in units of l0: the candidate list is rebuilt once two
    /// particles may have moved apart by it (see
    /// [`CandidateList::needs_rebuild`]). Default 0.6: on the hydraulic jump
    /// (h0 = 10 m, l0 = 0.1, `fast`) the first 10 s ran in 172 s against
    /// 189 s with 0.3, bit-identical (the jet moves the fastest particle
    /// 0.2 l0 a step, so 0.3 rebuilt the list every step; measured with the
    /// half-skin rule of the time). With the relative rule, 0.9 against 0.6
    /// on the h0 = 32 m case at C = 0.4 (680 steps resumed at t = 2 s, three
    /// interleaved pairs): 248 against 354 builds, but the longer rows cost
    /// in the weights what the builds save, 38-45 s against 40-43 s.
    pub skin: f64,
    /// Re-sort particles by cell every this many steps (0 = never). Default 50.
    pub sort_every: u32,
}

impl Default for NeighbourConfig {
    fn default() -> Self {
        Self {
            skin: 0.6,
            sort_every: 50,
        }
    }
}

impl Choice for NeighbourConfig {
    const INFO: ChoiceInfo = ChoiceInfo {
        name: "neighbours",
        summary: "neighbour search (cost only)",
        reference: "Verlet 1967, Phys. Rev. 159:98 (candidate lists)",
        params: &[
            Param::number(
                "skin",
                "l0",
                Range::Closed(0.0, 2.0),
                "Verlet skin: candidates rebuilt once two particles may have moved apart by it; results do not depend on it",
            ),
            Param::number(
                "sort_every",
                "steps",
                Range::NonNegative,
                "re-sort particles by cell every this many steps (0 = never); changes sums' round-off",
            ),
        ],
    };
}
use crate::par::DisjointWriter;
use crate::particles::Kind;
use rayon::prelude::*;

/// Geometry of neighbour queries: the box the grid covers and an optional
/// period in x.
#[derive(Clone, Copy, Debug)]
pub struct Space {
    pub min: Vector,
    pub max: Vector,
    /// Period length in x when the domain is periodic in x (`max[0] - min[0]`).
    pub period_x: Option<Real>,
}

impl Space {
    /// Displacement r_b − r_a, with the minimum-image convention in x when
    /// periodic.
    #[inline(always)]
    pub fn delta(&self, a: Vector, b: Vector) -> Vector {
        let mut dx = b[0] - a[0];
        if let Some(l) = self.period_x {
            dx -= l * (dx / l).round();
        }
        [dx, b[1] - a[1]]
    }

    /// Map a position back into the periodic box.
    #[inline(always)]
    pub fn wrap(&self, p: &mut Vector) {
        if let Some(l) = self.period_x {
            if p[0] < self.min[0] || p[0] >= self.max[0] {
                p[0] = self.min[0] + (p[0] - self.min[0]).rem_euclid(l);
                if p[0] >= self.max[0] {
                    p[0] = self.min[0];
                }
            }
        }
    }
}

/// Stable counting sort: `sorted` gets 0..keys.len() ordered by key. On
/// entry `start[k + 1]` holds the count of key k and `start[0]` is 0 (one
/// entry per key and one more); on exit `start[k]..start[k + 1]` indexes
/// key k's run in `sorted`.
fn counting_sort(keys: &[u32], start: &mut [u32], sorted: &mut Vec<u32>) {
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    sorted.resize(keys.len(), 0);
    // A cursor per key: start[k] advances to the old start[k + 1].
    for (i, &k) in keys.iter().enumerate() {
        let at = &mut start[k as usize];
        sorted[*at as usize] = i as u32;
        *at += 1;
    }
    for k in (1..start.len()).rev() {
        start[k] = start[k - 1];
    }
    start[0] = 0;
}

/// Cell list with a counting sort by cell.
#[derive(Debug, Default, Clone)]
pub struct CellGrid {
    origin: Vector,
    inv_cell: [Real; 2],
    nx: usize,
    ny: usize,
    periodic: bool,
    /// Cells are numbered column by column (y fastest) when the box is wider
    /// than tall, row by row otherwise: sorting particles by cell then keeps
    /// vertical neighbours close in memory in long channels (a narrow
    /// matrix band and better cache use).
    columns: bool,
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell `c`.
    cell_start: Vec<u32>,
    /// Particle indices ordered by cell.
    pub sorted: Vec<u32>,
    /// Their positions, in the same order (contiguous reads in the search).
    sorted_pos: Vec<Vector>,
    particle_cell: Vec<u32>,
}

impl CellGrid {
    /// Bin `pos` into square cells of at least `cut` on a side.
    pub fn build(&mut self, space: &Space, cut: Real, pos: &[Vector]) {
        let lx = space.max[0] - space.min[0];
        let ly = space.max[1] - space.min[1];
        self.periodic = space.period_x.is_some();
        // Periodic boxes are tiled exactly (cells a little larger than the
        // cut-off); open boxes use cells of exactly the cut-off.
        if self.periodic {
            self.nx = ((lx / cut).floor() as usize).max(1);
            self.inv_cell[0] = self.nx as Real / lx;
        } else {
            self.nx = ((lx / cut).ceil() as usize).max(1);
            self.inv_cell[0] = 1.0 / cut;
        }
        self.ny = ((ly / cut).ceil() as usize).max(1);
        self.inv_cell[1] = 1.0 / cut;
        self.origin = space.min;
        self.columns = lx > ly;
        let ncell = self.nx * self.ny;
        let n = pos.len();
        self.particle_cell.resize(n, 0);
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        {
            let (nx, ny, inv, o, cols) =
                (self.nx, self.ny, self.inv_cell, self.origin, self.columns);
            self.particle_cell
                .par_iter_mut()
                .with_min_len(crate::par::GRAIN)
                .zip(pos.par_iter())
                .for_each(|(c, p)| *c = cell_of(*p, o, inv, nx, ny, cols) as u32);
        }
        for &c in &self.particle_cell {
            self.cell_start[c as usize + 1] += 1;
        }
        counting_sort(&self.particle_cell, &mut self.cell_start, &mut self.sorted);
        self.sorted_pos.resize(n, [0.0; 2]);
        let sorted = &self.sorted;
        self.sorted_pos
            .par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .enumerate()
            .for_each(|(k, p)| *p = pos[sorted[k] as usize]);
    }

    /// Call `f(indices, positions)` for every run of consecutive cells in
    /// the block of cells that covers `[p − reach, p + reach]` on both axes
    /// (positions as of the grid build), in ascending cell index: with
    /// particles stored in the order of this grid's cells the indices come
    /// out (almost) sorted. Points outside the box read the border cells.
    #[inline(always)]
    pub fn for_each_strip(&self, p: Vector, reach: Real, mut f: impl FnMut(&[u32], &[Vector])) {
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        let span = |v: Real, o: Real, inv: Real| {
            (
                ((v - reach - o) * inv).floor() as i64,
                ((v + reach - o) * inv).floor() as i64,
            )
        };
        let (x0, x1) = span(p[0], self.origin[0], self.inv_cell[0]);
        let (y0, y1) = span(p[1], self.origin[1], self.inv_cell[1]);
        let (y0, y1) = (y0.clamp(0, ny - 1), y1.clamp(0, ny - 1));
        // Cells c0..=c1 are consecutive in `sorted`: one slice.
        let mut strip = |c0: i64, c1: i64| {
            let (a, b) = (
                self.cell_start[c0 as usize] as usize,
                self.cell_start[c1 as usize + 1] as usize,
            );
            f(&self.sorted[a..b], &self.sorted_pos[a..b]);
        };
        if !self.periodic {
            let (x0, x1) = (x0.clamp(0, nx - 1), x1.clamp(0, nx - 1));
            if self.columns {
                for x in x0..=x1 {
                    strip(x * ny + y0, x * ny + y1);
                }
            } else {
                for y in y0..=y1 {
                    strip(y * nx + x0, y * nx + x1);
                }
            }
            return;
        }
        // Periodic in x: the wrapped columns, each once, ascending (all of
        // them when the reach spans the period).
        let mut buf = [0i64; 8];
        let count = (x1 - x0 + 1) as usize;
        let all = count >= self.nx || count > buf.len();
        if !all {
            for (k, x) in (x0..=x1).enumerate() {
                buf[k] = x.rem_euclid(nx);
            }
            buf[..count].sort_unstable();
        }
        let xs = |k: usize| if all { k as i64 } else { buf[k] };
        let m = if all { self.nx } else { count };
        if self.columns {
            for k in 0..m {
                let x = xs(k);
                strip(x * ny + y0, x * ny + y1);
            }
        } else {
            for y in y0..=y1 {
                for k in 0..m {
                    let c = y * nx + xs(k);
                    strip(c, c);
                }
            }
        }
    }
}

#[inline(always)]
fn cell_of(p: Vector, o: Vector, inv: [Real; 2], nx: usize, ny: usize, columns: bool) -> usize {
    let cx = ((p[0] - o[0]) * inv[0]).floor();
    let cy = ((p[1] - o[1]) * inv[1]).floor();
    // Particles outside the box (an escape, caught by the run's checks) or
    // NaN positions land in a border cell instead of indexing out of range.
    let cx = if cx.is_nan() {
        0
    } else {
        (cx.max(0.0) as usize).min(nx - 1)
    };
    let cy = if cy.is_nan() {
        0
    } else {
        (cy.max(0.0) as usize).min(ny - 1)
    };
    if columns {
        cx * ny + cy
    } else {
        cy * nx + cx
    }
}

/// Verlet candidate list: for every non-dummy particle, the particles within
/// `cut = re_max + skin` at the time of the build, sorted by index.
#[derive(Debug, Default, Clone)]
pub struct CandidateList {
    pub cut: Real,
    pub skin: Real,
    /// Side of the grid's cells (the cut-off unless
    /// [`CandidateList::on_cells`] set it).
    cell: Real,
    pub offsets: Vec<u32>,
    pub index: Vec<u32>,
    build_pos: Vec<Vector>,
    pub grid: CellGrid,
    /// Number of builds so far (a work counter for the run record).
    pub builds: u64,
    chunks: Vec<BuildChunk>,
    /// First entry of each chunk's rows in `index` (scratch of the copy).
    chunk_start: Vec<u32>,
    /// New index of each particle during [`CandidateList::retain`].
    remap: Vec<u32>,
    /// Scratch of the relative-motion test in [`CandidateList::needs_rebuild`].
    motion: MotionBlocks,
}

/// Most rings of blocks the relative-motion test looks across; beyond, the
/// list is rebuilt (the particles have moved several cut-offs).
const MOTION_RINGS: usize = 4;

/// The relative-motion test of the candidate list. Particles are binned by
/// their position at the build into square blocks of the grid's cell size;
/// each block keeps the box of those positions and the box of the
/// particles' displacements since the build. A pair (i, j) that is not a
/// candidate was at least `cut = re + skin` apart, and at least the gap `D`
/// between its two blocks' position boxes; it is now closer than re only if
/// |Δr_i − Δr_j| exceeds max(skin, D − re), and that difference is at most
/// the largest distance between the two blocks' displacement boxes. Blocks
/// further apart than re + 2 max|Δr| need no test.
///
/// The binning depends on the build positions alone, so it is made once
/// per build (at the first test after it) and kept: each later test only
/// takes the displacement boxes, block by block in parallel.
#[derive(Debug, Default, Clone)]
struct MotionBlocks {
    nx: usize,
    ny: usize,
    /// Whether the binning below is of the current build positions.
    binned: bool,
    /// A build position lay outside the box (the ring bound would not hold).
    outside: bool,
    /// Per block: its slot in `used`, or `EMPTY_SLOT`.
    slot: Vec<u32>,
    /// Blocks holding particles, and per slot the box [x_min, y_min, x_max,
    /// y_max] of the build positions and of the displacements.
    used: Vec<u32>,
    pos_box: Vec<[Real; 4]>,
    disp_box: Vec<[Real; 4]>,
    /// The particles of slot k are `members[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    members: Vec<u32>,
    /// Scratch of the binning: each particle's slot.
    particle_slot: Vec<u32>,
}

const EMPTY_BOX: [Real; 4] = [
    Real::INFINITY,
    Real::INFINITY,
    Real::NEG_INFINITY,
    Real::NEG_INFINITY,
];

const EMPTY_SLOT: u32 = u32::MAX;

#[inline(always)]
fn grow(b: &mut [Real; 4], p: Vector) {
    b[0] = b[0].min(p[0]);
    b[1] = b[1].min(p[1]);
    b[2] = b[2].max(p[0]);
    b[3] = b[3].max(p[1]);
}

impl MotionBlocks {
    /// Bin `build_pos` into blocks of side `cell`: slots in order of first
    /// appearance, their position boxes and members.
    fn bin(&mut self, space: &Space, cell: Real, build_pos: &[Vector]) {
        let nx = (((space.max[0] - space.min[0]) / cell).ceil() as usize).max(1);
        let ny = (((space.max[1] - space.min[1]) / cell).ceil() as usize).max(1);
        for &b in &self.used {
            self.slot[b as usize] = EMPTY_SLOT;
        }
        if (nx, ny) != (self.nx, self.ny) || self.slot.len() != nx * ny {
            (self.nx, self.ny) = (nx, ny);
            self.slot.clear();
            self.slot.resize(nx * ny, EMPTY_SLOT);
        }
        self.used.clear();
        self.pos_box.clear();
        self.start.clear();
        self.start.push(0);
        self.particle_slot.clear();
        self.outside = false;
        for p in build_pos {
            let cx = ((p[0] - space.min[0]) / cell).floor();
            let cy = ((p[1] - space.min[1]) / cell).floor();
            if !(cx >= 0.0 && cy >= 0.0 && cx < nx as Real && cy < ny as Real) {
                self.outside = true;
                break;
            }
            let b = cy as usize * nx + cx as usize;
            if self.slot[b] == EMPTY_SLOT {
                self.slot[b] = self.used.len() as u32;
                self.used.push(b as u32);
                self.pos_box.push(EMPTY_BOX);
                self.start.push(0);
            }
            let k = self.slot[b] as usize;
            grow(&mut self.pos_box[k], *p);
            self.start[k + 1] += 1;
            self.particle_slot.push(k as u32);
        }
        self.binned = true;
        if self.outside {
            return;
        }
        counting_sort(&self.particle_slot, &mut self.start, &mut self.members);
        self.disp_box.resize(self.used.len(), EMPTY_BOX);
    }

    /// Whether every pair closer than `re` at `pos` is among the candidates
    /// built at `build_pos` (cut-off re + skin), given the largest
    /// displacement `max_disp`. False also when a particle lay outside the
    /// box at the build or the particles moved too far for the test.
    #[allow(clippy::too_many_arguments)]
    fn pairs_kept(
        &mut self,
        space: &Space,
        cell: Real,
        re: Real,
        skin: Real,
        max_disp: Real,
        build_pos: &[Vector],
        pos: &[Vector],
    ) -> bool {
        let reach = re + 2.0 * max_disp;
        // Blocks k apart on an axis have a gap of at least (k − 1) cell.
        let rings = (reach / cell).floor() as usize + 1;
        if rings > MOTION_RINGS {
            return false;
        }
        if !self.binned {
            self.bin(space, cell, build_pos);
        }
        if self.outside {
            return false;
        }
        let (start, members) = (&self.start, &self.members);
        self.disp_box
            .par_iter_mut()
            .with_min_len(64)
            .enumerate()
            .for_each(|(k, d)| {
                *d = EMPTY_BOX;
                for &i in &members[start[k] as usize..start[k + 1] as usize] {
                    let i = i as usize;
                    grow(d, space.delta(build_pos[i], pos[i]));
                }
            });
        let (nx, ny) = (self.nx, self.ny);
        let (slot, pos_box, disp_box) = (&self.slot, &self.pos_box, &self.disp_box);
        self.used
            .par_iter()
            .with_min_len(64)
            .enumerate()
            .all(|(ka, &a)| {
                let a = a as usize;
                let (ax, ay) = (a % nx, a / nx);
                let (pa, da) = (pos_box[ka], disp_box[ka]);
                for by in ay.saturating_sub(rings)..=(ay + rings).min(ny - 1) {
                    for bx in ax.saturating_sub(rings)..=(ax + rings).min(nx - 1) {
                        let b = by * nx + bx;
                        // Each unordered pair once (and the block with itself).
                        if b < a || slot[b] == EMPTY_SLOT {
                            continue;
                        }
                        let kb = slot[b] as usize;
                        let (pb, db) = (pos_box[kb], disp_box[kb]);
                        let gx = (pb[0] - pa[2]).max(pa[0] - pb[2]).max(0.0);
                        let gy = (pb[1] - pa[3]).max(pa[1] - pb[3]).max(0.0);
                        let gap = (gx * gx + gy * gy).sqrt();
                        if gap > reach {
                            continue;
                        }
                        let ex = (da[2] - db[0]).max(db[2] - da[0]);
                        let ey = (da[3] - db[1]).max(db[3] - da[1]);
                        let allowed = skin.max(gap - re);
                        if ex * ex + ey * ey >= allowed * allowed {
                            return false;
                        }
                    }
                }
                true
            })
    }
}

/// Rows per chunk of the candidate build.
const BUILD_ROWS: usize = 256;

/// Per-chunk output of a candidate build (kept between builds).
#[derive(Debug, Default, Clone)]
struct BuildChunk {
    idx: Vec<u32>,
    len: Vec<u32>,
}

/// Call `row(i, buffer)` for the rows `0..n`, in chunks of [`BUILD_ROWS`]
/// consecutive rows run in parallel, each chunk appending to its own
/// buffer (cleared first, kept between calls); returns the chunk count.
fn fill_chunks(
    chunks: &mut Vec<BuildChunk>,
    n: usize,
    row: impl Fn(usize, &mut BuildChunk) + Sync,
) -> usize {
    let nchunks = n.div_ceil(BUILD_ROWS);
    if chunks.len() < nchunks {
        chunks.resize_with(nchunks, Default::default);
    }
    chunks[..nchunks]
        .par_iter_mut()
        .enumerate()
        .for_each(|(c, buf)| {
            buf.idx.clear();
            buf.len.clear();
            for i in c * BUILD_ROWS..((c + 1) * BUILD_ROWS).min(n) {
                row(i, buf);
            }
        });
    nchunks
}

/// Insertion sort: linear on the nearly sorted rows the ordered cell walk produces.
#[inline]
fn insertion_sort(v: &mut [u32]) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && v[j - 1] > x {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

impl CandidateList {
    pub fn new(re_max: Real, skin: Real) -> Self {
        Self {
            cut: re_max + skin,
            skin,
            cell: re_max + skin,
            ..Default::default()
        }
    }

    /// Bin on square cells of side `cell`, whatever the cut-off: given the
    /// cells by which the particles are sorted, the rows come out of the
    /// cell walk nearly sorted, and sorting them costs little.
    pub fn on_cells(mut self, cell: Real) -> Self {
        self.cell = cell;
        self
    }

    /// Rebuild from scratch for `pos`: one pass over the cells writing into
    /// per-chunk buffers (reused between builds), then one copy into CSR.
    pub fn build(&mut self, space: &Space, pos: &[Vector], kind: &[Kind]) {
        let n = pos.len();
        self.grid.build(space, self.cell, pos);
        let cut = self.cut;
        let cut2 = self.cut * self.cut;
        let grid = &self.grid;
        let nchunks = fill_chunks(&mut self.chunks, n, |i, buf| {
            let start = buf.idx.len();
            if kind[i] != Kind::Dummy {
                let pi = pos[i];
                grid.for_each_strip(pi, cut, |ids, ps| {
                    // Branch-free: every candidate is written, and
                    // the length advances only for those kept (about
                    // half are, so a branch would mispredict).
                    buf.idx.reserve(ids.len());
                    let base = buf.idx.len();
                    let dst = &mut buf.idx.spare_capacity_mut()[..ids.len()];
                    let mut k = 0;
                    for (&j, &q) in ids.iter().zip(ps) {
                        dst[k].write(j);
                        let near = crate::math::norm2(space.delta(pi, q)) < cut2;
                        k += (near & (j as usize != i)) as usize;
                    }
                    // SAFETY: the first k spare slots were written above.
                    unsafe { buf.idx.set_len(base + k) };
                });
                insertion_sort(&mut buf.idx[start..]);
            }
            buf.len.push((buf.idx.len() - start) as u32);
        });
        self.concatenate(nchunks, n);
        self.build_pos.clear();
        self.build_pos.extend_from_slice(pos);
        self.motion.binned = false;
        self.builds += 1;
    }

    /// Rows `0..n` from the first `nchunks` chunk buffers into `offsets`
    /// and `index` (one prefix sum, then the chunks copied in parallel).
    fn concatenate(&mut self, nchunks: usize, n: usize) {
        self.offsets.resize(n + 1, 0);
        self.offsets[0] = 0;
        self.chunk_start.clear();
        let mut i = 0;
        for buf in &self.chunks[..nchunks] {
            self.chunk_start.push(self.offsets[i]);
            for &l in &buf.len {
                self.offsets[i + 1] = self.offsets[i] + l;
                i += 1;
            }
        }
        debug_assert_eq!(i, n);
        let total = self.offsets[n] as usize;
        self.index.resize(total, 0);
        let writer = DisjointWriter::new(&mut self.index);
        let starts = &self.chunk_start;
        self.chunks[..nchunks]
            .par_iter()
            .enumerate()
            .for_each(|(c, buf)| {
                let a = starts[c] as usize;
                // SAFETY: chunk c owns its rows, a contiguous range of index.
                let dst = unsafe { writer.slice(a..a + buf.idx.len()) };
                dst.copy_from_slice(&buf.idx);
            });
    }

    /// Drop the particles with `keep[i] == false` from the list, as the
    /// particle arrays drop them (the survivors renumbered in order): the
    /// list stays valid for the survivors' positions, so removing a few
    /// particles (an outflow, an open edge) costs one pass over the list
    /// instead of a rebuild. Rows stay sorted (the renumbering keeps order).
    pub fn retain(&mut self, keep: &[bool]) {
        let n_old = keep.len();
        assert_eq!(
            n_old + 1,
            self.offsets.len(),
            "retain: the list is of another particle count"
        );
        self.remap.clear();
        let mut next = 0u32;
        for &k in keep {
            self.remap.push(next);
            next += k as u32;
        }
        let (offsets, index, remap) = (&self.offsets, &self.index, &self.remap);
        let nchunks = fill_chunks(&mut self.chunks, n_old, |i, buf| {
            if !keep[i] {
                return;
            }
            let row = &index[offsets[i] as usize..offsets[i + 1] as usize];
            // Branch-free, as in the build.
            buf.idx.reserve(row.len());
            let base = buf.idx.len();
            let dst = &mut buf.idx.spare_capacity_mut()[..row.len()];
            let mut k = 0;
            for &j in row {
                dst[k].write(remap[j as usize]);
                k += keep[j as usize] as usize;
            }
            // SAFETY: the first k spare slots were written above.
            unsafe { buf.idx.set_len(base + k) };
            buf.len.push(k as u32);
        });
        self.concatenate(nchunks, next as usize);
        crate::particles::retain_by(&mut self.build_pos, keep);
        self.motion.binned = false;
    }

    /// Particles the list holds rows for.
    pub fn rows(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when a pair inside re_max may be missing from the list. Cheap
    /// first test: no particle has moved half the skin since the build.
    /// Else the relative test of [`MotionBlocks`]: a pair can only close in
    /// from beyond the cut-off if the two particles moved apart by more
    /// than the skin, so particles that move together (a jet) keep the list
    /// valid however far they went. Periodic boxes use the first test alone.
    pub fn needs_rebuild(&mut self, space: &Space, pos: &[Vector]) -> bool {
        if self.build_pos.len() != pos.len() {
            return true;
        }
        let half2 = 0.25 * self.skin * self.skin;
        let build_pos = &self.build_pos;
        let m = crate::par::max(pos.len(), |i| {
            crate::math::norm2(space.delta(build_pos[i], pos[i]))
        });
        if m.is_nan() {
            return true;
        }
        if m < half2 {
            return false;
        }
        if space.period_x.is_some() || self.skin <= 0.0 {
            return true;
        }
        let re = self.cut - self.skin;
        !self
            .motion
            .pairs_kept(space, self.cell, re, self.skin, m.sqrt(), build_pos, pos)
    }

    #[inline(always)]
    pub fn row(&self, i: usize) -> &[u32] {
        &self.index[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
}

/// Effective radii in metres.
#[derive(Clone, Copy, Debug)]
pub struct Radii {
    pub number_density: Real,
    pub gradient: Real,
    pub laplacian: Real,
}

impl Radii {
    pub fn max(&self) -> Real {
        self.number_density.max(self.gradient).max(self.laplacian)
    }
}

/// Which rows a refresh fills.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rows {
    /// Fluid rows only (viscosity at the start of the step); the gradient
    /// weights are left as they were (nothing reads them before the next
    /// full refresh).
    Fluid,
    /// Fluid and wall rows (number density, pressure, gradient).
    FluidAndWall,
}

/// Pairs inside the largest effective radius at the current positions, with
/// displacements and weights cached for every operator of the step.
///
/// Row `i` occupies `start(i)..start(i) + len[i]` (rows are aligned with the
/// candidate list, so a refresh needs no prefix sum).
#[derive(Debug, Default, Clone)]
pub struct Pairs {
    pub len: Vec<u32>,
    offsets: Vec<u32>,
    pub j: Vec<u32>,
    /// r_j − r_i.
    pub d: Vec<Vector>,
    pub w_nd: Vec<Real>,
    /// Gradient weights; empty when the gradient radius equals the
    /// number-density radius (then they are `w_nd`, see [`Pairs::w_grad`]).
    w_grad_own: Vec<Real>,
    /// Laplacian-radius weights, when that radius differs from the
    /// number-density one (else empty: [`Pairs::w_lap`] reads `w_nd`).
    w_lap_own: Vec<Real>,
    /// ∂w/∂r at the number-density radius; filled only when
    /// [`Pairs::slopes`] is set (the higher-order source).
    pub dw_nd: Vec<Real>,
    /// w'' + (d − 3) w'/r at the Laplacian radius, the pair weight of the
    /// higher-order Laplacian (Khayyer & Gotoh 2010); filled only when
    /// [`Pairs::higher_order_laplacian`] is set.
    pub w_hl: Vec<Real>,
    /// Fill `dw_nd` at each refresh.
    pub slopes: bool,
    /// Fill `w_hl` at each refresh.
    pub higher_order_laplacian: bool,
    /// Number of refreshes (work counter).
    pub refreshes: u64,
}

impl Pairs {
    /// Pairs that also cache ∂w/∂r (`slopes`) and the higher-order
    /// Laplacian weights (`higher_order_laplacian`).
    pub fn with_extras(slopes: bool, higher_order_laplacian: bool) -> Self {
        Self {
            slopes,
            higher_order_laplacian,
            ..Self::default()
        }
    }

    /// Gradient-radius weight of pair k.
    #[inline(always)]
    pub fn w_grad(&self, k: usize) -> Real {
        if self.w_grad_own.is_empty() {
            self.w_nd[k]
        } else {
            self.w_grad_own[k]
        }
    }

    /// Laplacian-radius weights of every pair slot (the number-density
    /// weights when the two radii are equal: computed and stored once).
    #[inline(always)]
    pub fn w_lap(&self) -> &[Real] {
        if self.w_lap_own.is_empty() {
            &self.w_nd
        } else {
            &self.w_lap_own
        }
    }

    /// |r_j − r_i|² of pair k.
    #[inline(always)]
    pub fn r2(&self, k: usize) -> Real {
        let d = self.d[k];
        d[0] * d[0] + d[1] * d[1]
    }

    #[inline(always)]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        let a = self.offsets[i] as usize;
        a..a + self.len[i] as usize
    }

    /// Recompute pairs and weights for `pos` from the candidate list.
    pub fn refresh<K: Kernel>(
        &mut self,
        cand: &CandidateList,
        space: &Space,
        radii: &Radii,
        pos: &[Vector],
        kind: &[Kind],
        rows: Rows,
    ) {
        let n = pos.len();
        let cap = cand.index.len();
        self.offsets.clear();
        self.offsets.extend_from_slice(&cand.offsets);
        self.len.resize(n, 0);
        self.j.resize(cap, 0);
        self.d.resize(cap, [0.0; 2]);
        self.w_nd.resize(cap, 0.0);
        let own_grad = radii.gradient != radii.number_density;
        // The fluid-only refresh feeds the viscous predictor, which reads no
        // gradient weight; the gradient always follows a full refresh.
        let fill_grad = own_grad && rows == Rows::FluidAndWall;
        let own_lap = radii.laplacian != radii.number_density;
        self.w_lap_own.resize(if own_lap { cap } else { 0 }, 0.0);
        self.w_grad_own.resize(if own_grad { cap } else { 0 }, 0.0);
        let (want_dw, want_hl) = (self.slopes, self.higher_order_laplacian);
        self.dw_nd.resize(if want_dw { cap } else { 0 }, 0.0);
        self.w_hl.resize(if want_hl { cap } else { 0 }, 0.0);
        let (wdw, whl) = (
            DisjointWriter::new(&mut self.dw_nd),
            DisjointWriter::new(&mut self.w_hl),
        );
        let re_max = radii.max();
        let re_max2 = re_max * re_max;
        let (wj, wd, wn, wg, wl) = (
            DisjointWriter::new(&mut self.j),
            DisjointWriter::new(&mut self.d),
            DisjointWriter::new(&mut self.w_nd),
            DisjointWriter::new(&mut self.w_grad_own),
            DisjointWriter::new(&mut self.w_lap_own),
        );
        let offsets = &cand.offsets;
        let simd = simd_available();
        self.len
            .par_iter_mut()
            .with_min_len(crate::par::GRAIN)
            .enumerate()
            .for_each(|(i, len)| {
                let take = match rows {
                    Rows::Fluid => kind[i] == Kind::Fluid,
                    Rows::FluidAndWall => kind[i] != Kind::Dummy,
                };
                if !take {
                    *len = 0;
                    return;
                }
                let range = offsets[i] as usize..offsets[i + 1] as usize;
                // SAFETY: each row writes only inside its own candidate range.
                let (rj, rd, rn) = unsafe {
                    (
                        wj.slice(range.clone()),
                        wd.slice(range.clone()),
                        wn.slice(range.clone()),
                    )
                };
                let rl = if own_lap {
                    unsafe { wl.slice(range.clone()) }
                } else {
                    &mut [][..]
                };
                let rg = if fill_grad {
                    unsafe { wg.slice(range.clone()) }
                } else {
                    &mut [][..]
                };
                // SAFETY: as above, each row writes only its own range.
                let rdw = if want_dw {
                    unsafe { wdw.slice(range.clone()) }
                } else {
                    &mut [][..]
                };
                let rhl = if want_hl {
                    unsafe { whl.slice(range.clone()) }
                } else {
                    &mut [][..]
                };
                let pi = pos[i];
                let mut k = 0;
                // Two passes. The first keeps the pairs inside re_max
                // branch-free (each candidate is written at slot k, and k
                // advances only when it is kept: a third or more fall
                // outside, so a branch would mispredict), with r² parked in
                // the weight slot; the second computes the weights of the
                // kept pairs only.
                for &j in &cand.index[range.clone()] {
                    let d = space.delta(pi, pos[j as usize]);
                    let r2 = d[0] * d[0] + d[1] * d[1];
                    rj[k] = j;
                    rd[k] = d;
                    rn[k] = r2;
                    k += (r2 < re_max2) as usize;
                }
                // One simple loop per weight array (each vectorises); the
                // number-density weights overwrite r² last.
                let r2s = &rn[..k];
                if fill_grad {
                    map_into(simd, &mut rg[..k], r2s, at(radii.gradient, K::w));
                }
                if own_lap {
                    map_into(simd, &mut rl[..k], r2s, at(radii.laplacian, K::w));
                }
                if want_dw {
                    map_into(simd, &mut rdw[..k], r2s, at(radii.number_density, K::dw));
                }
                if want_hl {
                    let hl = |r: Real, re: Real| {
                        let d = crate::math::DIM as Real;
                        let rr = r.max(0.01 * re);
                        K::d2w(r, re) + (d - 3.0) * K::dw(r, re) / rr
                    };
                    map_into(simd, &mut rhl[..k], r2s, at(radii.laplacian, hl));
                }
                map_in_place(simd, &mut rn[..k], at(radii.number_density, K::w));
                *len = k as u32;
            });
        self.refreshes += 1;
    }
}

/// The weight `f(r, re)` of a pair at squared distance `r2`, zero from `re` on.
#[inline(always)]
fn at(re: Real, f: impl Fn(Real, Real) -> Real + Copy) -> impl Fn(Real) -> Real + Copy {
    move |r2: Real| {
        let r = r2.sqrt();
        if r < re {
            f(r, re)
        } else {
            0.0
        }
    }
}

/// Whether the weight loops may run their AVX2 builds (checked at run time,
/// so the binary stays portable).
fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `out[m] = f(src[m])`, with the AVX2 build when `simd`. The weight
/// functions vectorise (square roots and divisions four at a time); without
/// fast-math flags the compiler neither fuses nor reorders, so both builds
/// give the same bits.
#[inline(always)]
fn map_into(simd: bool, out: &mut [Real], src: &[Real], f: impl Fn(Real) -> Real + Copy) {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: AVX2 was detected at run time.
        return unsafe { map_into_avx2(out, src, f) };
    }
    let _ = simd;
    map_into_plain(out, src, f)
}

#[inline(always)]
fn map_into_plain(out: &mut [Real], src: &[Real], f: impl Fn(Real) -> Real) {
    for (o, &s) in out.iter_mut().zip(src) {
        *o = f(s);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn map_into_avx2(out: &mut [Real], src: &[Real], f: impl Fn(Real) -> Real) {
    map_into_plain(out, src, f)
}

/// `v[m] = f(v[m])`, as [`map_into`].
#[inline(always)]
fn map_in_place(simd: bool, v: &mut [Real], f: impl Fn(Real) -> Real + Copy) {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: AVX2 was detected at run time.
        return unsafe { map_in_place_avx2(v, f) };
    }
    let _ = simd;
    map_in_place_plain(v, f)
}

#[inline(always)]
fn map_in_place_plain(v: &mut [Real], f: impl Fn(Real) -> Real) {
    for x in v.iter_mut() {
        *x = f(*x);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn map_in_place_avx2(v: &mut [Real], f: impl Fn(Real) -> Real) {
    map_in_place_plain(v, f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Standard;

    fn jittered(n: usize, seed: u64) -> Vec<Vector> {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64) / (1u64 << 31) as f64
        };
        (0..n).map(|_| [rnd() * 2.0, rnd() * 1.0]).collect()
    }

    /// Guards the neighbour search against a brute-force O(n²) scan,
    /// including the periodic minimum image.
    #[test]
    fn candidate_list_matches_brute_force() {
        // Wide boxes number cells by columns, tall ones by rows.
        for (wide, periodic) in [(true, false), (true, true), (false, false), (false, true)] {
            let mut pos = jittered(600, 7);
            let mut max = [2.0, 1.0];
            if !wide {
                pos.iter_mut().for_each(|p| p.swap(0, 1));
                max.swap(0, 1);
            }
            let kind = vec![Kind::Fluid; pos.len()];
            let space = Space {
                min: [0.0, 0.0],
                max,
                period_x: periodic.then_some(max[0]),
            };
            // Cells of the cut-off, and cells smaller than it (the sort
            // cells the simulation bins on).
            for cell in [None, Some(0.16), Some(0.07)] {
                let mut cand = CandidateList::new(0.15, 0.03);
                if let Some(c) = cell {
                    cand = cand.on_cells(c);
                }
                cand.build(&space, &pos, &kind);
                for i in 0..pos.len() {
                    let mut brute: Vec<u32> = (0..pos.len())
                        .filter(|&j| {
                            j != i && crate::math::norm2(space.delta(pos[i], pos[j])) < 0.18 * 0.18
                        })
                        .map(|j| j as u32)
                        .collect();
                    brute.sort_unstable();
                    assert_eq!(
                        cand.row(i),
                        &brute[..],
                        "row {i}, wide {wide}, periodic {periodic}, cell {cell:?}"
                    );
                }
            }
        }
    }

    /// Guards `retain`: dropping particles from a built list gives the list
    /// a build on the survivors gives (rows renumbered, still sorted), with
    /// dummy rows (empty) among them, and the rebuild test reads the
    /// survivors' build positions.
    #[test]
    fn retained_list_is_the_list_built_on_the_survivors() {
        let pos = jittered(900, 11);
        let kind: Vec<Kind> = (0..pos.len())
            .map(|i| {
                if i % 17 == 0 {
                    Kind::Dummy
                } else {
                    Kind::Fluid
                }
            })
            .collect();
        let space = Space {
            min: [0.0, 0.0],
            max: [2.0, 1.0],
            period_x: None,
        };
        let keep: Vec<bool> = (0..pos.len()).map(|i| i % 7 != 3 && i % 11 != 5).collect();
        let mut cand = CandidateList::new(0.15, 0.03).on_cells(0.16);
        cand.build(&space, &pos, &kind);
        cand.retain(&keep);
        let (mut pos2, mut kind2) = (pos.clone(), kind.clone());
        crate::particles::retain_by(&mut pos2, &keep);
        crate::particles::retain_by(&mut kind2, &keep);
        let mut fresh = CandidateList::new(0.15, 0.03).on_cells(0.16);
        fresh.build(&space, &pos2, &kind2);
        assert!(
            pos2.len() < pos.len() * 9 / 10,
            "{} of {}",
            pos2.len(),
            pos.len()
        );
        assert_eq!(cand.rows(), pos2.len());
        assert_eq!(cand.offsets, fresh.offsets);
        assert_eq!(cand.index, fresh.index);
        assert!(!cand.needs_rebuild(&space, &pos2));
    }

    #[test]
    fn weight_loops_give_the_same_bits_with_and_without_avx2() {
        use crate::kernel::{Kernel, Quadratic};
        if !simd_available() {
            return; // nothing to compare on this machine
        }
        let re = 0.31;
        let mut s = 11u64;
        let mut r2s: Vec<Real> = (0..1000)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                1.2 * re * re * ((s >> 11) as f64 / (1u64 << 53) as f64)
            })
            .collect();
        r2s.extend([0.0, 1e-12, re * re, re * re * (1.0 - 1e-16)]);
        fn both(r2s: &[Real], f: impl Fn(Real) -> Real + Copy) {
            let (mut a, mut b) = (vec![0.0; r2s.len()], vec![0.0; r2s.len()]);
            map_into(false, &mut a, r2s, f);
            map_into(true, &mut b, r2s, f);
            let (mut c, mut d) = (r2s.to_vec(), r2s.to_vec());
            map_in_place(false, &mut c, f);
            map_in_place(true, &mut d, f);
            for k in 0..r2s.len() {
                assert_eq!(a[k].to_bits(), b[k].to_bits(), "r2 {}", r2s[k]);
                assert_eq!(a[k].to_bits(), c[k].to_bits());
                assert_eq!(c[k].to_bits(), d[k].to_bits());
            }
        }
        both(&r2s, at(re, Standard::w));
        both(&r2s, at(re, Standard::dw));
        both(&r2s, at(re, Quadratic::w));
        both(
            &r2s,
            at(re, |r, re| {
                Standard::d2w(r, re) - Standard::dw(r, re) / r.max(0.01 * re)
            }),
        );
    }

    #[test]
    fn pairs_hold_weights_inside_each_radius() {
        let pos = jittered(400, 3);
        let kind = vec![Kind::Fluid; pos.len()];
        let space = Space {
            min: [0.0, 0.0],
            max: [2.0, 1.0],
            period_x: None,
        };
        let radii = Radii {
            number_density: 0.1,
            gradient: 0.1,
            laplacian: 0.15,
        };
        let mut cand = CandidateList::new(radii.max(), 0.02);
        cand.build(&space, &pos, &kind);
        let mut pairs = Pairs::default();
        pairs.refresh::<Standard>(&cand, &space, &radii, &pos, &kind, Rows::FluidAndWall);
        for i in 0..pos.len() {
            let expect = (0..pos.len())
                .filter(|&j| {
                    j != i && crate::math::norm2(space.delta(pos[i], pos[j])) < 0.15 * 0.15
                })
                .count();
            assert_eq!(pairs.range(i).len(), expect);
            for k in pairs.range(i) {
                let r = pairs.r2(k).sqrt();
                assert_eq!(pairs.w_nd[k] > 0.0, r < 0.1);
                assert!(pairs.w_lap()[k] > 0.0);
            }
        }
    }

    #[test]
    fn rebuild_is_requested_when_particles_move_apart_by_the_skin() {
        let mut pos = jittered(100, 1);
        let kind = vec![Kind::Fluid; pos.len()];
        let space = Space {
            min: [0.0, 0.0],
            max: [2.0, 1.0],
            period_x: None,
        };
        let mut cand = CandidateList::new(0.1, 0.04);
        cand.build(&space, &pos, &kind);
        assert!(!cand.needs_rebuild(&space, &pos));
        // Half the skin alone: the cheap test already says no.
        pos[5][0] += 0.019;
        assert!(!cand.needs_rebuild(&space, &pos));
        // Past half the skin but not the skin: no pair can have closed in.
        pos[5][0] += 0.002;
        assert!(!cand.needs_rebuild(&space, &pos));
        // The skin away from its resting neighbours: a rebuild.
        pos[5][0] += 0.02;
        assert!(cand.needs_rebuild(&space, &pos));
    }

    /// Every pair inside re at the moved positions, from a fresh build.
    fn pairs_within(space: &Space, pos: &[Vector], kind: &[Kind], re: Real) -> Vec<(u32, u32)> {
        let mut fresh = CandidateList::new(re, 0.0);
        fresh.build(space, pos, kind);
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for &j in fresh.row(i) {
                if crate::math::norm2(space.delta(pos[i], pos[j as usize])) < re * re {
                    v.push((i as u32, j));
                }
            }
        }
        v
    }

    /// The relative-motion tests' block: 1500 jittered particles in
    /// [0.5, 1] × [0.1, 0.9] of a 4 × 1 box, re = 0.1, skin 0.04.
    fn motion_block(seed: u64) -> (Space, Real, Real, Vec<Vector>) {
        let space = Space {
            min: [0.0, 0.0],
            max: [4.0, 1.0],
            period_x: None,
        };
        let base = jittered(1500, seed)
            .into_iter()
            .map(|p| [0.5 + 0.5 * p[0], 0.1 + 0.8 * p[1]])
            .collect();
        (space, 0.1, 0.04, base)
    }

    /// The relative-motion test never keeps a list that misses a pair: a
    /// lattice block carried as a whole (a jet) and sheared by random
    /// amounts, checked against a fresh build; a list kept after more than
    /// half a skin of motion shows the test can say no, a rebuild shows it
    /// can say yes.
    #[test]
    fn a_list_kept_after_motion_holds_every_pair() {
        let (space, re, skin, base) = motion_block(7);
        let kind = vec![Kind::Fluid; base.len()];
        let mut s = 11u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64) / (1u64 << 31) as f64
        };
        let (mut kept, mut rebuilt) = (0, 0);
        let mut cand = CandidateList::new(re, skin);
        for round in 0..120 {
            // Two motions per build: the second test reuses the blocks the
            // first binned from the build positions.
            if round % 2 == 0 {
                cand.build(&space, &base, &kind);
            }
            // A translation of up to 3 skins, a smooth shear of up to 1.5
            // skins across the block, a jump of up to 1.5 skins across
            // y = 0.5 (a shear layer) and a jitter of up to a skin.
            let (tx, ty) = (3.0 * skin * rnd(), skin * (rnd() - 0.5));
            let (shear, jump, jitter) = (
                1.5 * skin * rnd(),
                1.5 * skin * rnd().powi(2),
                skin * rnd().powi(2),
            );
            let moved: Vec<Vector> = base
                .iter()
                .map(|p| {
                    let layer = if p[1] > 0.5 { jump } else { 0.0 };
                    [
                        p[0] + tx + shear * (p[1] - 0.1) / 0.8 + layer + jitter * (rnd() - 0.5),
                        p[1] + ty + jitter * (rnd() - 0.5),
                    ]
                })
                .collect();
            if cand.needs_rebuild(&space, &moved) {
                rebuilt += 1;
                continue;
            }
            // Kept past the cheap test (tx alone is at least 0.02 most times).
            kept += (tx > 0.5 * skin) as usize;
            for (i, j) in pairs_within(&space, &moved, &kind, re) {
                assert!(
                    cand.row(i as usize).binary_search(&j).is_ok(),
                    "pair ({i}, {j}) missing from a kept list (shift {tx:.3}, shear {shear:.3})"
                );
            }
        }
        assert!(kept > 20 && rebuilt > 20, "kept {kept}, rebuilt {rebuilt}");
    }

    /// After a retain the relative-motion test bins the survivors afresh:
    /// a list binned, then thinned (every third particle gone, the rest
    /// renumbered), then sheared (the upper half sliding by 0.3 to 2 skins,
    /// with a jitter), is kept only when it holds every pair of the
    /// survivors; the small slides keep it, the large ones rebuild it.
    #[test]
    fn a_retained_list_is_binned_afresh() {
        let (space, re, skin, base) = motion_block(5);
        let kind = vec![Kind::Fluid; base.len()];
        let keep: Vec<bool> = (0..base.len()).map(|i| i % 3 != 0).collect();
        let survivors: Vec<Vector> = base
            .iter()
            .zip(&keep)
            .filter(|(_, &k)| k)
            .map(|(p, _)| *p)
            .collect();
        let (mut kept, mut rebuilt) = (0, 0);
        for (m, shift) in [0.3, 0.6, 0.9, 1.2, 2.0].into_iter().enumerate() {
            let mut cand = CandidateList::new(re, skin);
            cand.build(&space, &base, &kind);
            // Bins the build positions of all 1500.
            let _ = cand.needs_rebuild(
                &space,
                &base
                    .iter()
                    .map(|p| [p[0] + shift * skin, p[1]])
                    .collect::<Vec<_>>(),
            );
            cand.retain(&keep);
            let moved: Vec<Vector> = survivors
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    // The upper half slides by `shift` skins over the lower.
                    let jitter = 0.3 * skin * (((i * 7 + m) % 11) as Real / 10.0 - 0.5);
                    let slide = if p[1] > 0.5 { shift * skin } else { 0.0 };
                    [p[0] + slide + jitter, p[1] - jitter]
                })
                .collect();
            if cand.needs_rebuild(&space, &moved) {
                rebuilt += 1;
                continue;
            }
            kept += 1;
            let kind = vec![Kind::Fluid; moved.len()];
            for (i, j) in pairs_within(&space, &moved, &kind, re) {
                assert!(
                    cand.row(i as usize).binary_search(&j).is_ok(),
                    "pair ({i}, {j}) missing from a kept list after a retain (shift {shift})"
                );
            }
        }
        assert!(kept > 0 && rebuilt > 0, "kept {kept}, rebuilt {rebuilt}");
    }
}
