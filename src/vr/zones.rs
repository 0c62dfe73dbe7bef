//! DualSPHysics's `-vres` on the outputs of GenCase for a `<vres>` case (docs/vr.md §6): GenCase
//! writes one case per zone (`<casepath>_vres00.xml/.bi4`, `_vres01`, …; formulation spec
//! §14.1) and no `<casepath>.xml`. surge runs such a case with its Eulerian scheme instead of the
//! multi-domain coupling: the `<casedef>` that zone 0's XML keeps (the whole definition with its
//! `<vres>`) is generated again as one Eulerian case, `<casepath>.xml/.bi4` with per-particle
//! `Mass` and `Hvar` (src/vr/generate.rs), which the run then loads like any other case.
use crate::case::{CaseDef, LoadOptions};
use crate::error::{Error, Result};
use crate::io::solver_case::case_paths;
use std::path::Path;

/// When `<casepath>.xml` is missing and `<casepath>_vres00.xml` exists, writes the Eulerian case
/// `<casepath>.xml/.bi4` and returns a Run.out note; `Ok(None)` otherwise. `walls`: the
/// boundary the command line asks for, which the generation follows: `Some(1)` (`-dbc`) DBC
/// walls, generated with Boundary=1 and without the mDBC normals that an mDBC case (Boundary=2
/// with `<normals>`) otherwise gets (src/vr/mdbc.rs); `Some(2)` (`-mdbc`) mDBC walls with their
/// normals and each level's wall surface, also for a case whose XML says Boundary=1 (it needs
/// `<normals>`); `None` the XML's Boundary.
pub fn from_gencase_zones(
    casepath: &Path,
    walls: Option<i32>,
    date: &str,
) -> Result<Option<String>> {
    let (dir, name, xml, _) = case_paths(casepath);
    if xml.exists() {
        return Ok(None);
    }
    let zone0 = dir.join(format!("{name}_vres00.xml"));
    if !zone0.exists() {
        return Ok(None);
    }
    let doc = crate::case::xml::Document::load(&zone0)?;
    // The casedef copy keeps the Def's dp; zone 0 ran at the dp of its <constants> (`-dp:`).
    let dp = doc
        .root
        .child("execution")
        .and_then(|e| e.child("constants"))
        .and_then(|c| c.child("dp"))
        .and_then(|d| d.attr("value"))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .ok_or_else(|| {
            Error::format(&zone0, "-vres: <execution><constants><dp value> not found")
        })?;
    // The written Case.xml carries `VariableResolution=1` (and the Boundary of `-dbc`/`-mdbc`), so
    // that the loader and a later restart see the case as it runs.
    let mut doc = doc;
    set_parameters(&mut doc.root, walls);
    let mut case = CaseDef::from_document(
        doc,
        zone0.clone(),
        name.clone(),
        &LoadOptions { dp: Some(dp) },
    )?;
    if case.vres.is_none() {
        return Err(Error::Usage(format!(
            "-vres: {} has no active <casedef><vres>",
            zone0.display()
        )));
    }
    if let Some(b) = walls {
        case.parameters.boundary = b;
    }
    if case.parameters.boundary == 2 && case.normals.is_none() {
        return Err(Error::Usage(format!(
            "-vres{}: mDBC walls (Boundary=2) need the normals of a <casedef><normals> element, which {} does not have (or has inactive): add one (as GenCase needs) or run with DBC walls (-dbc)",
            if walls == Some(2) { " -mdbc" } else { "" },
            zone0.display()
        )));
    }
    case.parameters.variable_resolution = 1;
    let v = super::generate::generate_eulerian(&case)?;
    v.write(&case, &dir.join(&name), date)?;
    Ok(Some(format!(
        "-vres: {} was generated from the <vres> of {} as one Eulerian case ({} particles, dp {} .. {}); it keeps that XML's parameters (run it with -vres{})",
        xml.display(),
        zone0.display(),
        v.generated.np(),
        v.map.h_min() / v.map.h_over_dp,
        v.map.dp0,
        match walls {
            Some(1) => " -dbc",
            Some(2) => " -mdbc",
            _ => "",
        }
    )))
}

/// Sets `VariableResolution=1` (and `Boundary` to `walls`, when given) in
/// `<execution><parameters>`.
fn set_parameters(root: &mut crate::case::xml::Element, walls: Option<i32>) {
    use crate::case::xml::{Element, Node};
    fn child<'a>(e: &'a mut Element, name: &str) -> Option<&'a mut Element> {
        e.children.iter_mut().find_map(|n| match n {
            Node::Element(c) if c.name == name => Some(c),
            _ => None,
        })
    }
    let Some(params) = child(root, "execution").and_then(|e| child(e, "parameters")) else {
        return;
    };
    let mut set = |key: &str, value: &str| {
        let found = params.children.iter_mut().find_map(|n| match n {
            Node::Element(c) if c.name == "parameter" && c.attr("key") == Some(key) => Some(c),
            _ => None,
        });
        match found {
            Some(c) => c.set_attr("value", value),
            None => params.push(
                Element::new("parameter")
                    .with_attr("key", key)
                    .with_attr("value", value),
            ),
        }
    };
    set("VariableResolution", "1");
    if let Some(b) = walls {
        set("Boundary", &b.to_string());
    }
}
