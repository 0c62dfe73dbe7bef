//! The particle store: structure of arrays, boundary particles first (fixed, moving), then
//! fluid. Arrays are re-sorted by cell every step for locality; `idp` keeps the identity.
//! A value with no global state, so that a domain decomposition can hold one per sub-domain.

/// Particle type codes, as in Part files and VTK (`Type`).
pub const FIXED: u8 = 0;
pub const MOVING: u8 = 1;
pub const FLOATING: u8 = 2;
pub const FLUID: u8 = 3;

#[derive(Debug, Clone, Default)]
pub struct Particles {
    pub idp: Vec<u32>,
    pub kind: Vec<u8>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// State kept by the integrator: Verlet's n−1 values, or Symplectic's values at n.
    pub vel_m1: Vec<[f32; 3]>,
    pub rhop_m1: Vec<f32>,
    pub pos_m1: Vec<[f64; 3]>,
    /// Laminar+SPS stress τ̂ (xx, xy, xz, yy, yz, zz); empty for other viscosities.
    pub tau: Vec<[f32; 6]>,
    /// Number of boundary particles (they come first).
    pub npb: usize,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.idp.len()
    }
    pub fn is_empty(&self) -> bool {
        self.idp.is_empty()
    }
    pub fn nfluid(&self) -> usize {
        self.len() - self.npb
    }

    /// Reorders every array by `perm` (new position i takes old particle perm[i]), within
    /// `[first, first + perm.len())`.
    pub fn permute(&mut self, first: usize, perm: &[u32], scratch: &mut Scratch) {
        apply(&mut self.idp, first, perm, &mut scratch.u32s);
        apply(&mut self.kind, first, perm, &mut scratch.u8s);
        apply(&mut self.pos, first, perm, &mut scratch.f64x3);
        apply(&mut self.pos_m1, first, perm, &mut scratch.f64x3);
        apply(&mut self.vel, first, perm, &mut scratch.f32x3);
        apply(&mut self.vel_m1, first, perm, &mut scratch.f32x3);
        apply(&mut self.rhop, first, perm, &mut scratch.f32s);
        apply(&mut self.rhop_m1, first, perm, &mut scratch.f32s);
        if !self.tau.is_empty() {
            apply(&mut self.tau, first, perm, &mut scratch.f32x6);
        }
    }

    /// Removes the particles whose `keep` flag is false (order of the others is kept).
    pub fn retain(&mut self, keep: &[bool]) {
        let removed_bound = keep[..self.npb].iter().filter(|k| !**k).count();
        retain(&mut self.idp, keep);
        retain(&mut self.kind, keep);
        retain(&mut self.pos, keep);
        retain(&mut self.pos_m1, keep);
        retain(&mut self.vel, keep);
        retain(&mut self.vel_m1, keep);
        retain(&mut self.rhop, keep);
        retain(&mut self.rhop_m1, keep);
        if !self.tau.is_empty() {
            retain(&mut self.tau, keep);
        }
        self.npb -= removed_bound;
    }
}

/// Reorders `v[first..first + perm.len()]` by `perm` (new position i takes old element
/// `first + perm[i]`), through the buffer `tmp`: the permutation of [`Particles::permute`],
/// also for per-particle state kept outside the store.
pub fn apply<T: Copy>(v: &mut [T], first: usize, perm: &[u32], tmp: &mut Vec<T>) {
    tmp.clear();
    tmp.extend(perm.iter().map(|&p| v[first + p as usize]));
    v[first..first + perm.len()].copy_from_slice(tmp);
}

/// Keeps the elements of `v` whose `keep` flag is true, in order: the removal of
/// [`Particles::retain`], also for per-particle state kept outside the store.
pub fn retain<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
    let mut w = 0;
    for r in 0..v.len() {
        if keep[r] {
            v[w] = v[r];
            w += 1;
        }
    }
    v.truncate(w);
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Debug, Default)]
pub struct Scratch {
    u32s: Vec<u32>,
    u8s: Vec<u8>,
    f64x3: Vec<[f64; 3]>,
    f32x3: Vec<[f32; 3]>,
    f32s: Vec<f32>,
    f32x6: Vec<[f32; 6]>,
}
