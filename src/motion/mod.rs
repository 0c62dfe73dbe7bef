//! Moving boundaries (formulation spec §10): the `<motion>` model of Case.xml, wave paddles, and
//! the driver that moves the moving-boundary particles after each step.
//!
//! * [`xform`] rigid transforms (pure translation or rotation matrix);
//! * [`movement`] the movement types and their closed forms; [`file`] motion from a file;
//! * [`timeline`] begin/next/finish chains evaluated exactly at any time;
//! * [`parse`] `<motion>` → model with file:line errors;
//! * [`biesel`] dispersion and transfer functions; [`wavepaddle`] piston and flap paddles;
//! * [`MotionDriver`] (here) the per-step update of §10.3.
pub mod biesel;
pub mod file;
pub mod movement;
pub mod parse;
pub mod timeline;
pub mod wavepaddle;
pub mod xform;

use crate::error::{Error, Result};
use crate::generator::BlockKind;
use crate::io::solver_case::MkBlockInfo;
use crate::sph::particles::{MOVING, Particles};
use parse::MotionModel;
use wavepaddle::Paddle;
use xform::Xform;

/// What gives the pose of one motion object `ref` (one moving block).
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Index in the flattened object tree.
    Object(usize),
    /// Index in the paddles.
    Paddle(usize),
}

/// The moving-boundary update of spec §10.3, owned by the simulation as an `Option` (a case
/// without moving blocks has none and pays nothing).
#[derive(Debug, Clone)]
pub struct MotionDriver {
    model: MotionModel,
    paddles: Vec<Paddle>,
    /// By motion ref (0..n).
    sources: Vec<Source>,
    /// Motion ref of each moving particle, by Idp − `first_moving`.
    ref_of: Vec<u32>,
    first_moving: u32,
    two_d: bool,
    world: Vec<Xform>,
    step: Vec<Option<Xform>>,
}

impl MotionDriver {
    /// Builds the driver from the parsed `<motion>`, the paddles and the particle blocks of the
    /// case (moving blocks carry `refmotion`). `counts` = fixed, moving, floating, fluid.
    pub fn new(
        model: MotionModel,
        paddles: Vec<Paddle>,
        blocks: &[MkBlockInfo],
        counts: [u64; 4],
        two_d: bool,
        motion_loc: &crate::error::Location,
    ) -> Result<MotionDriver> {
        let moving: Vec<&MkBlockInfo> = blocks
            .iter()
            .filter(|b| b.kind == BlockKind::Moving)
            .collect();
        let nref = moving
            .iter()
            .filter_map(|b| b.refmotion)
            .max()
            .map_or(0, |m| m as usize + 1);
        let mut sources = Vec::with_capacity(nref);
        for r in 0..nref as u32 {
            let idx = model.objects.iter().position(|o| o.real == Some(r)).ok_or_else(|| {
                Error::case(
                    motion_loc,
                    format!("no <objreal ref=\"{r}\"> in <motion> for the moving block with refmotion={r}"),
                )
            })?;
            sources.push(Source::Object(idx));
        }
        for (pi, p) in paddles.iter().enumerate() {
            let b = moving.iter().find(|b| b.mkrel == p.mkbound).ok_or_else(|| {
                Error::case(
                    &p.loc,
                    format!(
                        "wave paddle <mkbound value=\"{}\">: there is no moving block with mkbound {} (the paddle needs an <objreal> with an mvnull placeholder)",
                        p.mkbound, p.mkbound
                    ),
                )
            })?;
            let r = b.refmotion.unwrap_or(0) as usize;
            let Source::Object(oi) = sources[r] else {
                return Err(Error::case(
                    &p.loc,
                    format!("mkbound {} is driven by two wave paddles", p.mkbound),
                ));
            };
            let mut o = Some(oi);
            while let Some(i) = o {
                let node = &model.objects[i];
                if !node.is_placeholder() {
                    return Err(Error::case(
                        &node.loc,
                        format!(
                            "mkbound {} is a wave paddle, so its motion object (and its parents) may only hold mvnull/wait placeholders",
                            p.mkbound
                        ),
                    ));
                }
                o = node.parent;
            }
            sources[r] = Source::Paddle(pi);
        }
        let first_moving = counts[0] as u32;
        let mut ref_of = vec![u32::MAX; counts[1] as usize];
        for b in &moving {
            let r = b.refmotion.unwrap_or(0);
            for id in b.begin..b.end() {
                ref_of[(id - first_moving) as usize] = r;
            }
        }
        let n = model.objects.len();
        Ok(MotionDriver {
            model,
            paddles,
            sources,
            ref_of,
            first_moving,
            two_d,
            world: vec![Xform::IDENTITY; n],
            step: Vec::new(),
        })
    }

    /// Number of motion objects driven (moving blocks).
    pub fn nobjects(&self) -> usize {
        self.sources.len()
    }

    /// Number of wave paddles.
    pub fn npaddles(&self) -> usize {
        self.paddles.len()
    }

    fn eval_world(&mut self, t: f64) {
        for i in 0..self.model.objects.len() {
            let local = self.model.objects[i].timeline.pose_at(t);
            self.world[i] = match self.model.objects[i].parent {
                Some(p) => self.world[p].then_after(&local),
                None => local,
            };
        }
    }

    /// Pose at time t of motion object `r` relative to its initial position (spec §10.1:
    /// composed with its parents').
    pub fn pose(&mut self, r: usize, t: f64) -> Xform {
        match self.sources[r] {
            Source::Paddle(p) => self.paddles[p].pose(t),
            Source::Object(o) => {
                self.eval_world(t);
                self.world[o]
            }
        }
    }

    /// The motion of every object over [t, t+dt]: None when it does not move.
    fn step_transforms(&mut self, t: f64, dt: f64) {
        let n = self.sources.len();
        let mut before = vec![Xform::IDENTITY; n];
        self.eval_world(t);
        for (r, b) in before.iter_mut().enumerate() {
            *b = match self.sources[r] {
                Source::Paddle(p) => self.paddles[p].pose(t),
                Source::Object(o) => self.world[o],
            };
        }
        self.eval_world(t + dt);
        self.step.clear();
        for (r, b) in before.iter().enumerate() {
            let after = match self.sources[r] {
                Source::Paddle(p) => self.paddles[p].pose(t + dt),
                Source::Object(o) => self.world[o],
            };
            let mut m = after.then_after(&b.inverse());
            if !m.rotates {
                // Spec §10.2: in 2D linear motions have no y component.
                if self.two_d {
                    m.t[1] = 0.0;
                }
                if m.t == [0.0; 3] {
                    self.step.push(None);
                    continue;
                }
            }
            self.step.push(Some(m));
        }
    }

    /// The transform of the last step ([`MotionDriver::apply`]) of boundary particle `i`; None
    /// when it is not a moving particle or its object did not move.
    fn step_of(&self, p: &Particles, i: usize) -> Option<Xform> {
        if p.kind[i] != MOVING {
            return None;
        }
        let r = self.ref_of[(p.idp[i] - self.first_moving) as usize];
        self.step.get(r as usize).copied().flatten()
    }

    /// Turns the mDBC ghost vectors `nor` (by Idp) of the moving particles with the rotation
    /// of the step [`MotionDriver::apply`] just made (translations leave them unchanged).
    pub fn rotate_normals(&self, p: &Particles, nor: &mut [[f32; 3]]) {
        for i in 0..p.npb {
            if let Some(m) = self.step_of(p, i).filter(|m| m.rotates)
                && let Some(n) = nor.get_mut(p.idp[i] as usize)
            {
                *n = m.rotate(n.map(|x| x as f64)).map(|x| x as f32);
            }
        }
    }

    /// Moves the moving-boundary particles from t to t+dt and gives them the step velocity
    /// Δx/dt (spec §10.3); the others keep the velocity the integrator gave them (zero).
    pub fn apply(&mut self, p: &mut Particles, t: f64, dt: f64) {
        self.step_transforms(t, dt);
        if self.step.iter().all(|s| s.is_none()) {
            return;
        }
        let inv_dt = 1.0 / dt;
        for i in 0..p.npb {
            let Some(m) = self.step_of(p, i) else {
                continue;
            };
            let x = p.pos[i];
            if m.rotates {
                let y = m.apply(x);
                p.vel[i] = [0, 1, 2].map(|k| ((y[k] - x[k]) * inv_dt) as f32);
                p.pos[i] = y;
            } else {
                // Linear motion: v = Δx/dt exactly (the motion module's `linvel`).
                p.vel[i] = m.t.map(|d| (d * inv_dt) as f32);
                p.pos[i] = [x[0] + m.t[0], x[1] + m.t[1], x[2] + m.t[2]];
            }
        }
    }
}

#[cfg(test)]
mod tests;
