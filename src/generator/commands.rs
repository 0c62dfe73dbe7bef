//! The interpreter of `<geometry><commands>`: runs `<mainlist>` (and the `<list>`s it calls with
//! `<runlist>`) in order against the drawing grid. Every command of the examples is handled;
//! anything else is an error naming the element, because it would change the particles.
use super::draw::{DrawCtx, DrawMode, DrawState};
use super::fill::{FillKinds, flood};
use super::grid::{Cell, Grid};
use super::shapes::{draw_primitive, surface_primitive};
use super::shapes_out::{ShapeMode, ShapeRecorder};
use crate::case::CaseDef;
use crate::case::expr::Eval;
use crate::case::xml::Element;
use crate::error::{Error, Result};
use std::collections::HashMap;

pub struct Interpreter<'a> {
    case: &'a CaseDef,
    pub grid: Grid,
    pub state: DrawState,
    pub eval: Eval,
    lists: HashMap<String, &'a Element>,
    pub warnings: Vec<String>,
    depth: usize,
    /// Boundary mkbound values that some command drew (for checks against `<motion>`).
    pub operations: usize,
    /// `<setshapemode>` / `<shapeout>`: the shapes recorded and the shape files made.
    pub shapes: ShapeRecorder,
    /// `<setnormalinvert invert>`: the orientation of the shapes recorded for `<normals>`
    /// (last value given; `None` when the case never sets it).
    pub normal_invert: Option<bool>,
}

impl<'a> Interpreter<'a> {
    pub fn new(case: &'a CaseDef, grid: Grid) -> Self {
        Interpreter {
            case,
            grid,
            state: DrawState::default(),
            eval: case.eval.clone(),
            lists: HashMap::new(),
            warnings: Vec::new(),
            depth: 0,
            operations: 0,
            shapes: ShapeRecorder::default(),
            normal_invert: None,
        }
    }

    /// Runs the `<mainlist>` of `<commands>`.
    pub fn run_commands(&mut self, commands: &'a Element) -> Result<()> {
        for l in commands.elements() {
            match l.name.as_str() {
                "list" => {
                    l.mark_used();
                    let name = l.require_attr("name")?.to_string();
                    self.lists.insert(name, l);
                }
                "mainlist" => {}
                other => {
                    return Err(Error::case(
                        &l.loc,
                        format!(
                            "unexpected <{other}> in <commands> (expected <mainlist> or <list>)"
                        ),
                    ));
                }
            }
        }
        let main = commands.require_child("mainlist")?;
        self.run_list(main)
    }

    fn warn_once(&mut self, msg: String) {
        if !self.warnings.contains(&msg) {
            self.warnings.push(msg);
        }
    }

    fn mk_value(&self, el: &Element, max: u16, what: &str) -> Result<u16> {
        let mk = self.eval.int(el, "mk")?;
        if mk < 0 || mk >= max as i64 {
            return Err(Error::case(
                &el.loc,
                format!(
                    "{what} mk {mk} is outside 0..{} allowed by <mkconfig {}count=\"{max}\">",
                    max as i64 - 1,
                    if what == "fluid" { "fluid" } else { "bound" }
                ),
            ));
        }
        Ok(mk as u16)
    }

    pub fn run_list(&mut self, list: &'a Element) -> Result<()> {
        self.depth += 1;
        if self.depth > 64 {
            return Err(Error::case(
                &list.loc,
                "runlist recursion deeper than 64 levels",
            ));
        }
        for el in list.elements() {
            el.mark_used();
            self.operations += 1;
            self.run_command(el)?;
        }
        self.depth -= 1;
        Ok(())
    }

    fn run_command(&mut self, el: &'a Element) -> Result<()> {
        let mk = &self.case.mkconfig;
        match el.name.as_str() {
            "setmkfluid" => {
                let m = self.mk_value(el, mk.fluidcount, "fluid")?;
                self.state.cell = Cell::fluid(m);
            }
            "setmkbound" => {
                let m = self.mk_value(el, mk.boundcount, "bound")?;
                self.state.cell = Cell::bound(m);
            }
            "setmkvoid" => self.state.cell = Cell::VOID,
            "setdrawmode" => {
                let m = el.require_attr("mode")?;
                self.state.mode = match m.trim().to_ascii_lowercase().as_str() {
                    "full" => DrawMode::Full,
                    "face" => DrawMode::Face,
                    "solid" => DrawMode::Solid,
                    "wire" => DrawMode::Wire,
                    other => {
                        return Err(Error::case(
                            &el.loc,
                            format!(
                                "unknown draw mode '{other}' (expected full, face, solid or wire)"
                            ),
                        ));
                    }
                };
            }
            "setshapemode" => {
                // Only selects which shapes go to shapeout files; particles do not change.
                self.shapes.mode =
                    ShapeMode::parse(&el.text()).map_err(|m| Error::case(&el.loc, m))?;
            }
            "shapeout" => self.shapeout(el)?,
            "setactive" => {
                if let Some(v) = self.eval.opt_bool(el, "drawpoints")? {
                    self.state.draw_points = v;
                }
                if let Some(v) = self.eval.opt_bool(el, "drawshapes")? {
                    self.shapes.active = v;
                }
            }
            "setnormalinvert" => {
                // Orientation of the shapes for <normals> (see generator::normals): the normal
                // of a boundary particle is the vector to its nearest surface point, which does
                // not depend on it; it is kept for the report.
                self.normal_invert = Some(self.eval.opt_bool(el, "invert")?.unwrap_or(true));
            }
            "resetdraw" => {
                // [EXP, CaseDambreak2DVRes] GenCase's `<resetdraw/>` ends a list drawn with
                // `<setactive drawpoints="0">` and the main list then creates particles again, so
                // it restores the default drawing state (mode, mk, active flags, matrix) and the
                // default shape mode. Shape files already made stay.
                self.state = DrawState::default();
                self.shapes.mode = ShapeMode::default();
                self.shapes.active = true;
            }
            "move" => {
                let d = self.eval.point_or(el, 0.0)?;
                self.state.translate(d);
            }
            "scale" => {
                let s = self.eval.point_or(el, 1.0)?;
                self.state.scale(s);
            }
            "rotate" => {
                let ang = self.eval.num(el, "ang")?;
                let axis = self.eval.point_or(el, 0.0)?;
                if axis == [0.0; 3] {
                    return Err(Error::case(
                        &el.loc,
                        "rotate needs a non-zero axis (x, y, z)",
                    ));
                }
                self.state.rotate(ang, axis);
            }
            "matrixreset" => self.state.matrix = nalgebra::Matrix4::identity(),
            "newvar" | "newvarcte" => self.eval.define_from(el)?,
            "runlist" => {
                let name = el.require_attr("name")?;
                let l = *self.lists.get(name).ok_or_else(|| {
                    Error::case(
                        &el.loc,
                        format!("runlist: no <list name=\"{name}\"> in <commands>"),
                    )
                })?;
                self.run_list(l)?;
            }
            "fillbox" | "fillpoint" | "fillvoidpoint" => self.fill(el)?,
            _ => {
                let mut ctx = DrawCtx {
                    grid: &mut self.grid,
                    state: &self.state,
                    eval: &self.eval,
                    case_dir: self.case.dir(),
                    mdbc: self.case.parameters.boundary == 2,
                };
                if !draw_primitive(el, &mut ctx)? {
                    return Err(Error::case(
                        &el.loc,
                        format!("unsupported command <{}> in the command list", el.name),
                    ));
                }
                if self.shapes.wants(self.state.cell)
                    && let Some(geom) = surface_primitive(el, &ctx)?
                {
                    self.shapes.record(geom, self.state.cell);
                }
            }
        }
        Ok(())
    }

    /// `<shapeout file="X" [reset]>`: the shapes recorded since the previous shapeout become
    /// `<Case>_X_Dp.vtk` / `<Case>_X_Actual.vtk` (written with the other outputs).
    fn shapeout(&mut self, el: &Element) -> Result<()> {
        let name = el.attr("file").unwrap_or("").to_string();
        if name
            .chars()
            .any(|c| matches!(c, '/' | '\\' | ':') || c.is_control())
        {
            return Err(Error::case(
                &el.loc,
                format!(
                    "<shapeout file=\"{name}\">: the name must not contain a path (it becomes <Case>_{name}_Dp.vtk next to the other outputs)"
                ),
            ));
        }
        // GenCase's `reset`: every shapeout here starts a new recording anyway (see shapes_out).
        self.eval.opt_bool(el, "reset")?;
        let mk = &self.case.mkconfig;
        let made =
            self.shapes
                .shapeout(&name, &self.grid.lat, mk.mkboundfirst(), mk.mkfluidfirst());
        if made == 0 {
            self.warn_once(format!(
                "{}: <shapeout file=\"{name}\">: no shapes were recorded since the previous shapeout (see <setshapemode> and <setactive drawshapes>); no file is written",
                el.loc
            ));
        }
        Ok(())
    }

    fn fill(&mut self, el: &Element) -> Result<()> {
        let seed = self.state.apply(self.eval.point(el)?);
        let kinds = match el.name.as_str() {
            "fillvoidpoint" => FillKinds {
                void: true,
                fluid: false,
                bound: false,
            },
            _ => FillKinds::parse(&el.require_child("modefill")?.text(), &el.loc)?,
        };
        if !self.state.draw_points {
            return Ok(());
        }
        let lat = self.grid.lat.clone();
        let (lo, hi) = if el.name == "fillbox" {
            let p = self.eval.point(el.require_child("point")?)?;
            let s = self.eval.point(el.require_child("size")?)?;
            let (a, b) = (
                self.state.apply(p),
                self.state.apply([p[0] + s[0], p[1] + s[1], p[2] + s[2]]),
            );
            let mut lo = [0usize; 3];
            let mut hi = [0usize; 3];
            for k in 0..3 {
                let (l, h) = lat.strict_range(k, a[k].min(b[k]), a[k].max(b[k]));
                match lat.clip(k, l, h) {
                    Some((l, h)) => {
                        lo[k] = l;
                        hi[k] = h;
                    }
                    None => {
                        self.warn_once(format!("{}: the fill box holds no lattice node", el.loc));
                        return Ok(());
                    }
                }
            }
            (lo, hi)
        } else {
            ([0; 3], [lat.n[0] - 1, lat.n[1] - 1, lat.n[2] - 1])
        };
        let Some(seed_ijk) = self.grid.nearest(seed) else {
            return Err(Error::case(
                &el.loc,
                format!(
                    "fill seed ({}, {}, {}) lies outside the domain",
                    seed[0], seed[1], seed[2]
                ),
            ));
        };
        let r = flood(&mut self.grid, seed_ijk, kinds, lo, hi, self.state.cell);
        if r.filled == 0 {
            self.warn_once(format!(
                "{}: the fill seed is not on a node of the given modefill kind; nothing was filled",
                el.loc
            ));
        }
        if el.name != "fillbox" && r.touched_domain_edge {
            return Err(Error::case(
                &el.loc,
                format!(
                    "the fill from ({}, {}, {}) leaked out to the limits of the domain: the region around the seed is not closed by boundary particles",
                    seed[0], seed[1], seed[2]
                ),
            ));
        }
        Ok(())
    }
}
