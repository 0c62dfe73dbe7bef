//! What the SPH core supports: the case features it rejects (instead of running wrong
//! physics) and those it ignores with a warning; and the special features it runs
//! (`<motion>`, `<special><wavepaddles>`, `<special><damping>`), built from the case here.

use crate::error::{Error, Result};
use crate::io::solver_case::LoadedCase;
use crate::motion::{MotionDriver, parse as motion_parse, wavepaddle};
use crate::sph::damping::Damping;

/// The special features of a case, ready for the simulation, with a line each for Run.out.
#[derive(Debug, Default)]
pub struct Specials {
    pub motion: Option<MotionDriver>,
    pub damping: Option<Damping>,
    /// Run.out descriptions (None when inactive).
    pub motion_text: Option<String>,
    pub damping_text: Option<String>,
}

/// Rejects case features that the SPH core does not implement yet (instead of running wrong
/// physics); returns warnings for the features that are ignored without changing the physics,
/// and the moving boundaries, wave paddles and damping zones of the case.
pub fn check_supported(case: &LoadedCase) -> Result<(Vec<String>, Specials)> {
    let mut warnings = Vec::new();
    let loc = |e: &crate::case::xml::Element| e.loc.clone();
    if case.counts[2] > 0 || !case.floatings.is_empty() {
        return Err(Error::Usage(format!(
            "floating bodies are not supported yet (the case has {} floating particles in {} bodies)",
            case.counts[2],
            case.floatings.len().max(1)
        )));
    }
    let exe = case.xml.root.child("execution");
    let mut specials = Specials::default();
    let mut paddles = Vec::new();
    if let Some(special) = exe.and_then(|e| e.child("special")) {
        for c in special.elements() {
            if c.is_disabled() {
                continue;
            }
            match c.name.as_str() {
                // Computed by crate::post::gauges (unsupported gauge kinds are errors there).
                "gauges" => {}
                "wavepaddles" => {
                    let g = case.constants.gravity64;
                    let gmod = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
                    let (ps, w) = wavepaddle::parse(c, gmod)?;
                    for q in &ps {
                        if q.order == 2 {
                            warnings.push(format!(
                                "{}: waveorder=2 uses the second-order piston term of Madsen (1971); it is not verified against DualSPHysics",
                                q.loc
                            ));
                        }
                    }
                    paddles.extend(ps);
                    warnings.extend(w);
                }
                "damping" => {
                    let d = Damping::parse(c)?;
                    if !d.zones.is_empty() {
                        specials.damping_text = Some(format!(
                            "{} damping zone(s) on fluid velocities",
                            d.zones.len()
                        ));
                        specials.damping = Some(d);
                    }
                }
                other => {
                    return Err(Error::case(
                        &loc(c),
                        format!("<special><{other}> is not supported yet"),
                    ));
                }
            }
        }
    }
    if case.counts[1] > 0 {
        let motion = exe
            .and_then(|e| e.child("motion"))
            .ok_or_else(|| Error::Usage("the case has moving particles but no <motion>".into()))?;
        let mut dirs = vec![case.dir.clone()];
        if let Ok(cwd) = std::env::current_dir()
            && cwd != case.dir
        {
            dirs.push(cwd);
        }
        let model = motion_parse::parse(motion, &dirs)?;
        let driver = MotionDriver::new(
            model,
            paddles,
            &case.blocks,
            case.counts,
            case.constants.data2d,
            &motion.loc,
        )?;
        specials.motion_text = Some(format!(
            "{} moving object(s), {} driven by wave paddles; boundary particles moved to t+dt after each step with v=Δx/dt",
            driver.nobjects(),
            driver.npaddles()
        ));
        specials.motion = Some(driver);
    } else if let Some(q) = paddles.first() {
        return Err(Error::case(
            &q.loc,
            format!(
                "wave paddle mkbound {}: the case has no moving particles",
                q.mkbound
            ),
        ));
    }
    Ok((warnings, specials))
}
