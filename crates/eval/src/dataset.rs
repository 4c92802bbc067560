//! Same-connectivity collections (a folder of meshes sharing one vertex numbering, identity
//! ground truth, optional `symmetry.vts`) and the BCICP dataset layout of ../shared/datasets
//! (FAUST_r, TOSCA_r): `test_pairs.txt`,
//! `<shape>.off`, `corres/<shape>.vts` and `corres/<shape>.sym.vts` (1-based landmark ids), and
//! peers' maps in `maps/<METHOD>.zip` (`<METHOD>/<A>_<B>.map`: line v is the vertex of B matched
//! to vertex v of A; 1-based except BIM, which is 0-based; `NaN` where a method gives none).

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::EvalError;

const MESH_EXTENSIONS: [&str; 3] = ["off", "obj", "ply"];

/// A pair of shapes to match, source first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pair {
    /// Source shape name.
    pub source: String,
    /// Target shape name.
    pub target: String,
}

/// One collection folder.
#[derive(Debug, Clone)]
pub struct Collection {
    /// The folder.
    pub dir: PathBuf,
    /// Its name (the folder name).
    pub name: String,
    /// The pairs of `test_pairs.txt`, in order.
    pub pairs: Vec<Pair>,
}

fn bad(path: &Path, message: String) -> EvalError {
    EvalError::Dataset {
        path: path.to_path_buf(),
        message,
    }
}

impl Collection {
    /// Reads `dir/test_pairs.txt` (two names a line, tab or space separated). A folder without
    /// one is a same-connectivity collection: every pair of its meshes (.off, .obj, .ply) in
    /// name order, each vertex its own ground truth (see [`Collection::landmarks`]).
    pub fn open(dir: impl AsRef<Path>) -> Result<Self, EvalError> {
        let dir = dir.as_ref().to_path_buf();
        let path = dir.join("test_pairs.txt");
        if !path.is_file() {
            return Self::same_connectivity(dir);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| bad(&path, e.to_string()))?;
        let mut pairs = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            match (it.next(), it.next()) {
                (Some(a), Some(b)) => pairs.push(Pair {
                    source: a.into(),
                    target: b.into(),
                }),
                (None, _) => {}
                _ => {
                    return Err(bad(
                        &path,
                        format!("line {}: expected two shape names", i + 1),
                    ))
                }
            }
        }
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        Ok(Collection { dir, name, pairs })
    }

    fn same_connectivity(dir: PathBuf) -> Result<Self, EvalError> {
        let entries = std::fs::read_dir(&dir).map_err(|e| bad(&dir, e.to_string()))?;
        let mut shapes: Vec<String> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| MESH_EXTENSIONS.contains(&e))
            })
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().to_string()))
            .collect();
        shapes.sort();
        shapes.dedup();
        if shapes.len() < 2 {
            return Err(bad(
                &dir,
                "no test_pairs.txt and fewer than two meshes: not a collection".into(),
            ));
        }
        let mut pairs = Vec::new();
        for (i, a) in shapes.iter().enumerate() {
            for b in &shapes[i + 1..] {
                pairs.push(Pair {
                    source: a.clone(),
                    target: b.clone(),
                });
            }
        }
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        Ok(Collection { dir, name, pairs })
    }

    /// Path of a shape's mesh: `<shape>.off`, or `.obj` / `.ply` where only that exists.
    pub fn mesh_path(&self, shape: &str) -> PathBuf {
        MESH_EXTENSIONS
            .iter()
            .map(|e| self.dir.join(format!("{shape}.{e}")))
            .find(|p| p.is_file())
            .unwrap_or_else(|| self.dir.join(format!("{shape}.off")))
    }

    fn read_ids(&self, path: &Path) -> Result<Vec<usize>, EvalError> {
        let text = std::fs::read_to_string(path).map_err(|e| bad(path, e.to_string()))?;
        text.lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| {
                let v: usize = l
                    .trim()
                    .parse()
                    .map_err(|_| bad(path, format!("line {}: not a vertex id: {l:?}", i + 1)))?;
                v.checked_sub(1)
                    .ok_or_else(|| bad(path, format!("line {}: ids are 1-based, found 0", i + 1)))
            })
            .collect()
    }

    /// The landmark vertices of a shape, 0-based: `corres/<shape>.vts`, or — in a
    /// same-connectivity collection without one — every vertex of the mesh file.
    pub fn landmarks(&self, shape: &str) -> Result<Vec<usize>, EvalError> {
        let p = self.dir.join("corres").join(format!("{shape}.vts"));
        if p.is_file() {
            return self.read_ids(&p);
        }
        let mesh = self.mesh_path(shape);
        let (_, raw) = asmw_mesh::io::read_raw(&mesh).map_err(|e| bad(&mesh, e.to_string()))?;
        Ok((0..raw.positions.len()).collect())
    }

    /// The symmetric counterparts of the landmarks, 0-based, if the collection has them:
    /// `corres/<shape>.sym.vts`, or a collection-wide `symmetry.vts` (line v: the mirror vertex
    /// of vertex v, 1-based) with the every-vertex landmarks of a same-connectivity collection.
    pub fn symmetric_landmarks(&self, shape: &str) -> Result<Option<Vec<usize>>, EvalError> {
        let p = self.dir.join("corres").join(format!("{shape}.sym.vts"));
        if p.is_file() {
            return self.read_ids(&p).map(Some);
        }
        let all = self.dir.join("symmetry.vts");
        if all.is_file()
            && !self
                .dir
                .join("corres")
                .join(format!("{shape}.vts"))
                .is_file()
        {
            let sym = self.read_ids(&all)?;
            let n = self.landmarks(shape)?.len();
            if sym.len() != n || sym.iter().any(|&v| v >= n) {
                return Err(bad(
                    &all,
                    format!(
                        "{} entries (or one out of range) for {shape}'s {n} vertices",
                        sym.len()
                    ),
                ));
            }
            return Ok(Some(sym));
        }
        Ok(None)
    }
}

impl Collection {
    /// The peers' methods with a map archive in `maps/`, sorted.
    pub fn peer_methods(&self) -> Vec<String> {
        let mut out: Vec<String> = std::fs::read_dir(self.dir.join("maps"))
            .map(|r| {
                r.filter_map(|e| e.ok())
                    .filter_map(|e| {
                        let p = e.path();
                        (p.extension().is_some_and(|x| x == "zip"))
                            .then(|| p.file_stem().map(|s| s.to_string_lossy().to_string()))
                            .flatten()
                    })
                    .collect()
            })
            .unwrap_or_default();
        out.sort();
        out
    }

    /// The peer `method`'s map from `source` to `target`: for each source vertex (file
    /// numbering), its target vertex (file numbering, 0-based) or `None` where the method gives
    /// none. `Ok(None)` when the archive holds no map for this pair.
    pub fn peer_map(
        &self,
        method: &str,
        source: &str,
        target: &str,
    ) -> Result<Option<Vec<Option<usize>>>, EvalError> {
        let path = self.dir.join("maps").join(format!("{method}.zip"));
        let file = std::fs::File::open(&path).map_err(|e| bad(&path, e.to_string()))?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| bad(&path, e.to_string()))?;
        let suffix = format!("{source}_{target}.map");
        let Some(name) = archive
            .file_names()
            .filter_map(|n| n.ok().map(|n| n.to_string()))
            .find(|n| n.rsplit('/').next() == Some(suffix.as_str()))
        else {
            return Ok(None);
        };
        let mut text = String::new();
        archive
            .by_name(&name)
            .map_err(|e| bad(&path, e.to_string()))?
            .read_to_string(&mut text)
            .map_err(|e| bad(&path, format!("{name}: {e}")))?;
        let one_based = method != "BIM";
        let mut map = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() {
                continue;
            }
            if t.eq_ignore_ascii_case("nan") {
                map.push(None);
                continue;
            }
            let v: f64 = t.parse().map_err(|_| {
                bad(
                    &path,
                    format!("{name} line {}: not a vertex id: {t:?}", i + 1),
                )
            })?;
            let v = v as i64 - i64::from(one_based);
            map.push((v >= 0).then_some(v as usize));
        }
        Ok(Some(map))
    }
}
