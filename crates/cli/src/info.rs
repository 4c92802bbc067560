//! `asmw info`: what a mesh file holds and what loading it had to repair.

use std::path::PathBuf;

use asmw_mesh::io::read_mesh;
use asmw_mesh::RepairOptions;
use serde_json::json;

use crate::Failure;

#[derive(clap::Args)]
pub struct InfoArgs {
    /// Mesh file (.off, .obj, .ply; case-insensitive).
    mesh: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Leave non-manifold edges and vertices as they are (reported as warnings) instead of
    /// splitting them.
    #[arg(long)]
    allow_non_manifold: bool,
}

pub fn run(args: &InfoArgs) -> Result<(), Failure> {
    let opts = if args.allow_non_manifold {
        RepairOptions {
            allow_non_manifold: true,
            ..RepairOptions::strict()
        }
    } else {
        crate::repair_options()
    };
    let loaded = read_mesh(&args.mesh, &opts).map_err(Failure::input)?;
    let m = &loaded.mesh;
    let t = m.topology();
    let bbox = m.bounding_box();
    let area = m.total_area();
    let mean_edge = m.mean_edge_length();
    let repairs: Vec<String> = loaded
        .report
        .repairs
        .iter()
        .map(|r| r.to_string())
        .collect();
    let warnings: Vec<String> = loaded.report.messages();
    let closed = t.component_closed.iter().filter(|&&c| c).count();
    if args.json {
        let v = json!({
            "file": args.mesh.display().to_string(),
            "format": loaded.format.name(),
            "vertices": m.vertex_count(),
            "faces": m.face_count(),
            "edges": m.edge_count(),
            "file_vertices": loaded.report.file_vertex_count,
            "file_faces": loaded.report.file_face_count,
            "components": t.components,
            "closed_components": closed,
            "boundary_loops": t.boundary_loops,
            "euler_characteristic": m.euler_characteristic(),
            "area": area,
            "mean_edge_length": mean_edge,
            "bounding_box": {"min": bbox.min, "max": bbox.max},
            "repairs": repairs,
            "warnings": warnings,
        });
        println!("{v}");
    } else {
        println!("file                  {}", args.mesh.display());
        println!("format                {}", loaded.format.name());
        println!(
            "vertices              {} (file: {})",
            m.vertex_count(),
            loaded.report.file_vertex_count
        );
        println!(
            "faces                 {} triangles (file: {} faces)",
            m.face_count(),
            loaded.report.file_face_count
        );
        println!("edges                 {}", m.edge_count());
        println!("components            {} ({closed} closed)", t.components);
        println!("boundary loops        {}", t.boundary_loops);
        println!("euler characteristic  {}", m.euler_characteristic());
        println!("area                  {area:.6}");
        println!("mean edge length      {mean_edge:.6}");
        println!(
            "bounding box          [{:.4}, {:.4}, {:.4}] – [{:.4}, {:.4}, {:.4}]",
            bbox.min[0], bbox.min[1], bbox.min[2], bbox.max[0], bbox.max[1], bbox.max[2]
        );
        if warnings.is_empty() {
            println!("repairs and warnings  none");
        } else {
            println!("repairs and warnings");
            for w in &warnings {
                println!("  - {w}");
            }
        }
    }
    Ok(())
}
