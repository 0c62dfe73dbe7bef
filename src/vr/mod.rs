//! surge's variable resolution (issue 7; equations and derivation in docs/vr.md): the Eulerian
//! scheme of the talk and a Lagrangian one ([`scheme`]).
//!
//! * [`scheme`]: what a particle's mass and h follow (`VariableResolution=1|2`).
//! * [`map`]: the resolution map h(x), m(x), dp(x) from `<vres><bufferbox>`.
//! * [`generate`]: one case whose particles follow the map (spacing, mass and h), with the
//!   per-particle `Mass` and `Hvar` arrays in Case.bi4.
//! * [`relax`]: the packing of the transition band that puts its particles in equilibrium.
//! * [`solver`]: the integrator (grad-h kernel term, mass sources, DBC, Symplectic).
//! * `lanes`: the solver's pair loop in 8-wide lanes (as the uniform solver's).
//! * [`mdbc`]: mDBC wall densities (`Boundary=2`) with each particle's mass and h.
//! * [`stepper`]: the integrator behind the `sph::Stepper` interface that `surge run` drives.
//! * [`load`]: the map and masses of a case loaded by `surge run` (Case.bi4 or a restart PART).
//! * [`zones`]: a GenCase multi-zone VRes case turned into one Eulerian case (`-vres`).
pub mod generate;
mod lanes;
pub mod load;
pub mod map;
pub mod mdbc;
pub mod relax;
pub mod scheme;
pub mod solver;
pub mod stepper;
pub mod zones;
