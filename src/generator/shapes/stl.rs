//! `<drawfilestl file="...">`: the triangles of an STL file (binary or ASCII), drawn as a
//! surface. The file name is relative to the folder of the case definition. Optional children
//! `<drawscale x y z/>` and `<drawmove x y z/>` scale, then move, the file's points before the
//! current transformation (`<move>`, `<rotate>` … of the command list) is applied.
//!
//! Rasterisation: every triangle selects the nodes within [`SURFACE_HALF_WIDTH`]·dp of it (see
//! [`geom`](crate::generator::shapes::geom)), the rule fitted on GenCase's sloping prism faces
//! and checked on the STL structure of 07_WavemakerFile. Because the band is about 1.2·dp thick across every
//! triangle and covers the triangles' edges and corners, a closed STL surface rasterises to a
//! closed node surface: a flood fill cannot leak through it. `full` and `face` modes draw that
//! surface; `solid` and `wire` are not supported for STL files (an error).
use super::geom::{Face, P3, SURFACE_HALF_WIDTH, for_each_near_face};
use crate::case::xml::Element;
use crate::error::{Error, Result};
use crate::generator::draw::{DrawCtx, DrawMode};
use crate::generator::shapes_out::ShapeGeom;
use std::path::{Path, PathBuf};

/// Reads the triangles of an STL file (binary or ASCII).
pub fn read_stl(path: &Path) -> Result<Vec<[P3; 3]>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_stl(&bytes).map_err(|m| Error::format(path, format!("not a valid STL file: {m}")))
}

/// Parses STL bytes. A file whose size is 84 + 50·(triangle count at byte 80) is binary (many
/// binary files also start with "solid"); otherwise it must be ASCII STL.
pub fn parse_stl(bytes: &[u8]) -> std::result::Result<Vec<[P3; 3]>, String> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if bytes.len() as u64 == 84 + 50 * n {
            return Ok(parse_binary(bytes, n as usize));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        if bytes.len() >= 84 {
            let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]);
            format!(
                "binary STL of {} bytes, but its header announces {n} triangles ({} bytes)",
                bytes.len(),
                84 + 50 * n as u64
            )
        } else {
            format!(
                "{} bytes: too short for a binary STL and not ASCII text",
                bytes.len()
            )
        }
    })?;
    parse_ascii(text)
}

fn parse_binary(bytes: &[u8], n: usize) -> Vec<[P3; 3]> {
    let f =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
    (0..n)
        .map(|t| {
            let base = 84 + 50 * t + 12; // skip the normal
            let v = |i: usize| {
                let o = base + 12 * i;
                [f(o), f(o + 4), f(o + 8)]
            };
            [v(0), v(1), v(2)]
        })
        .collect()
}

fn parse_ascii(text: &str) -> std::result::Result<Vec<[P3; 3]>, String> {
    let mut tris = Vec::new();
    let mut cur: Vec<P3> = Vec::new();
    let mut in_facet = false;
    let mut seen_solid = false;
    for (ln, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        let Some(kw) = w.next() else { continue };
        let at = |m: &str| format!("line {}: {m}", ln + 1);
        match kw.to_ascii_lowercase().as_str() {
            "solid" => seen_solid = true,
            "endsolid" | "outer" | "endloop" => {}
            "facet" => {
                if in_facet {
                    return Err(at("'facet' inside another facet"));
                }
                in_facet = true;
                cur.clear();
            }
            "vertex" => {
                if !in_facet {
                    return Err(at("'vertex' outside a facet"));
                }
                let mut p = [0.0; 3];
                for c in &mut p {
                    let s = w.next().ok_or_else(|| at("vertex needs 3 coordinates"))?;
                    *c = s
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| at(&format!("bad coordinate '{s}'")))?;
                }
                cur.push(p);
            }
            "endfacet" => {
                if !in_facet || cur.len() != 3 {
                    return Err(at(&format!(
                        "a facet must have exactly 3 vertices, found {}",
                        cur.len()
                    )));
                }
                tris.push([cur[0], cur[1], cur[2]]);
                in_facet = false;
            }
            other => return Err(at(&format!("unexpected '{other}'"))),
        }
    }
    if !seen_solid {
        return Err("neither a binary STL nor an ASCII STL ('solid' … 'endsolid')".into());
    }
    if in_facet {
        return Err("the file ends inside a facet".into());
    }
    Ok(tris)
}

/// The STL path and the `<drawscale>` / `<drawmove>` of a `<drawfilestl>`.
fn stl_input(el: &Element, ctx: &DrawCtx) -> Result<(PathBuf, P3, P3)> {
    let file = el.require_attr("file")?;
    let path = ctx.case_dir.join(file);
    let mut scale = [1.0; 3];
    let mut shift = [0.0; 3];
    for c in el.elements() {
        c.mark_used();
        match c.name.as_str() {
            "drawscale" => scale = ctx.eval.point_or(c, 1.0)?,
            "drawmove" => shift = ctx.eval.point_or(c, 0.0)?,
            other => {
                return Err(Error::case(
                    &c.loc,
                    format!(
                        "unsupported <{other}> in <drawfilestl> (expected <drawscale> or <drawmove>)"
                    ),
                ));
            }
        }
    }
    Ok((path, scale, shift))
}

/// Reads the triangles of the file (an error naming the element when it cannot be read or holds
/// no triangle).
fn load(el: &Element, path: &Path) -> Result<Vec<[P3; 3]>> {
    let tris = read_stl(path).map_err(|e| {
        let why = match e {
            Error::Io { source, .. } => format!("cannot read it: {source}"),
            Error::Format { msg, .. } => msg,
            other => other.to_string(),
        };
        Error::case(&el.loc, format!("STL file '{}': {why}", path.display()))
    })?;
    if tris.is_empty() {
        return Err(Error::case(
            &el.loc,
            format!("STL file '{}' holds no triangles", path.display()),
        ));
    }
    Ok(tris)
}

/// A triangle of the file scaled, moved, then transformed by the current matrix.
fn placed(ctx: &DrawCtx, scale: P3, shift: P3, t: &[P3; 3]) -> Vec<P3> {
    t.iter()
        .map(|p| {
            ctx.state.apply([
                p[0] * scale[0] + shift[0],
                p[1] * scale[1] + shift[1],
                p[2] * scale[2] + shift[2],
            ])
        })
        .collect()
}

/// The surface of a `<drawfilestl>` for shape output: its triangles, placed as drawn.
/// 07_WavemakerFile's structure (20 triangles on 12 distinct points) gives GenCase's
/// `shapes:20 points:12`.
pub fn surface(el: &Element, ctx: &DrawCtx) -> Result<ShapeGeom> {
    let (path, scale, shift) = stl_input(el, ctx)?;
    let tris = load(el, &path)?;
    Ok(ShapeGeom::Polygons(
        tris.iter().map(|t| placed(ctx, scale, shift, t)).collect(),
    ))
}

pub fn draw(el: &Element, ctx: &mut DrawCtx) -> Result<()> {
    let (path, scale, shift) = stl_input(el, ctx)?;
    let mode = ctx.state.mode;
    if matches!(mode, DrawMode::Solid | DrawMode::Wire) {
        return Err(Error::case(
            &el.loc,
            "<drawfilestl> is only supported in draw mode full or face (set <setdrawmode mode=\"full\"/> before it)",
        ));
    }
    let tris = load(el, &path)?;
    if !ctx.state.draw_points {
        return Ok(());
    }
    let lat = ctx.grid.lat.clone();
    let cell = ctx.state.cell;
    for t in &tris {
        let face = Face::new(placed(ctx, scale, shift, t), lat.dp);
        for_each_near_face(&lat, &face, SURFACE_HALF_WIDTH, |ijk| {
            ctx.grid.set(ijk, cell)
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::expr::Eval;
    use crate::generator::draw::DrawState;
    use crate::generator::grid::{Cell, Grid};
    use crate::generator::shapes::prism::tests::{element, lat};

    /// ASCII STL of the cube [0, 1]³ (12 triangles).
    fn cube_ascii() -> String {
        let v = |i: usize| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64];
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut s = String::from("solid cube\n");
        for q in quads {
            for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
                s.push_str("  facet normal 0 0 0\n    outer loop\n");
                for i in t {
                    let p = v(i);
                    s.push_str(&format!("      vertex {} {} {}\n", p[0], p[1], p[2]));
                }
                s.push_str("    endloop\n  endfacet\n");
            }
        }
        s.push_str("endsolid cube\n");
        s
    }

    fn binary(tris: &[[P3; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b.extend((tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend([0u8; 12]);
            for p in t {
                for c in p {
                    b.extend((*c as f32).to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        b
    }

    fn run_file(xml: &str, dir: &Path, mode: DrawMode, state_move: [f64; 3]) -> Result<Grid> {
        let el = element(xml);
        let mut grid = Grid::new(lat(0.25, [-1.0; 3], [3.0; 3]));
        let mut state = DrawState {
            mode,
            cell: Cell::bound(0),
            ..DrawState::default()
        };
        state.translate(state_move);
        let eval = Eval::default();
        let mut ctx = DrawCtx {
            grid: &mut grid,
            state: &state,
            eval: &eval,
            case_dir: dir,
            mdbc: false,
        };
        draw(&el, &mut ctx)?;
        Ok(grid)
    }

    fn count(g: &Grid) -> usize {
        g.cells.iter().filter(|c| !c.is_void()).count()
    }

    #[test]
    fn ascii_and_binary_cube() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("cube.stl"), cube_ascii()).unwrap();
        let tris = parse_stl(cube_ascii().as_bytes()).unwrap();
        assert_eq!(tris.len(), 12);
        std::fs::write(dir.path().join("cubeb.stl"), binary(&tris)).unwrap();
        // Cube surface on a dp = 0.25 lattice: 5³ − 3³ = 98 nodes.
        for f in ["cube.stl", "cubeb.stl"] {
            let xml = format!(r#"<drawfilestl file="{f}"/>"#);
            let g = run_file(&xml, dir.path(), DrawMode::Full, [0.0; 3]).unwrap();
            assert_eq!(count(&g), 98, "{f}");
        }
        // Moved by (0.5, 0, 0) and scaled by 2 along z: 5 × 5 × 9 box surface.
        let xml = r#"<drawfilestl file="cube.stl"><drawscale x="1" y="1" z="2"/></drawfilestl>"#;
        let g = run_file(xml, dir.path(), DrawMode::Full, [0.5, 0.0, 0.0]).unwrap();
        assert_eq!(count(&g), 5 * 5 * 9 - 3 * 3 * 7);
        let lat = &g.lat;
        let first = g.cells.iter().position(|c| !c.is_void()).unwrap();
        assert!((lat.pos(lat.ijk(first))[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn rotated_stl_surface_is_closed_for_fills() {
        // The unit cube, rotated by 37° about (1, 1, 0.3) and moved off the lattice, rasterised
        // on dp = 0.05: a fill from its centre must stay inside.
        use crate::generator::fill::{FillKinds, flood};
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("cube.stl"), cube_ascii()).unwrap();
        let el = element(r#"<drawfilestl file="cube.stl"/>"#);
        let l = lat(0.05, [-1.0; 3], [2.5; 3]);
        let mut grid = Grid::new(l.clone());
        let mut state = DrawState {
            mode: DrawMode::Full,
            cell: Cell::bound(0),
            ..DrawState::default()
        };
        state.translate([0.513, 0.271, 0.117]);
        state.rotate(37.0, [1.0, 1.0, 0.3]);
        let eval = Eval::default();
        let mut ctx = DrawCtx {
            grid: &mut grid,
            state: &state,
            eval: &eval,
            case_dir: dir.path(),
            mdbc: false,
        };
        draw(&el, &mut ctx).unwrap();
        let centre = grid.nearest(state.apply([0.5; 3])).unwrap();
        let void = FillKinds {
            void: true,
            fluid: false,
            bound: false,
        };
        let hi = [l.n[0] - 1, l.n[1] - 1, l.n[2] - 1];
        let r = flood(&mut grid, centre, void, [0; 3], hi, Cell::fluid(0));
        assert!(!r.touched_domain_edge);
        // Roughly the cube's volume less the surface band.
        assert!(r.filled > 4000 && r.filled < 8000, "{}", r.filled);
    }

    #[test]
    fn missing_and_malformed_files() {
        let dir = tempfile::tempdir().unwrap();
        let e = run_file(
            r#"<drawfilestl file="nope.stl"/>"#,
            dir.path(),
            DrawMode::Full,
            [0.0; 3],
        )
        .unwrap_err();
        assert!(e.to_string().contains("nope.stl"), "{e}");
        std::fs::write(
            dir.path().join("bad.stl"),
            "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 zz\n",
        )
        .unwrap();
        let e = run_file(
            r#"<drawfilestl file="bad.stl"/>"#,
            dir.path(),
            DrawMode::Full,
            [0.0; 3],
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("bad.stl") && e.to_string().contains("line 4"),
            "{e}"
        );
        // Truncated binary file.
        let mut b = binary(&parse_stl(cube_ascii().as_bytes()).unwrap());
        b.truncate(500);
        b[0] = 0xff;
        std::fs::write(dir.path().join("trunc.stl"), b).unwrap();
        let e = run_file(
            r#"<drawfilestl file="trunc.stl"/>"#,
            dir.path(),
            DrawMode::Full,
            [0.0; 3],
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("trunc.stl") && e.to_string().contains("12 triangles"),
            "{e}"
        );
        let e = run_file(r#"<drawfilestl/>"#, dir.path(), DrawMode::Full, [0.0; 3]).unwrap_err();
        assert!(e.to_string().contains("file"), "{e}");
    }
}
