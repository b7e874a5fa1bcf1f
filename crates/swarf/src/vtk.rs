//! ParaView output: VTK XML unstructured grids (`.vtu`, one per frame, particles as
//! vertices, binary data inline in base64) and the `.pvd` collection that lists them.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;

/// A field on the particles of one frame.
pub enum Field<'a> {
    /// One value per particle.
    Scalar(&'a str, &'a [f64]),
    /// A 2D vector per particle (written with z = 0).
    Vector(&'a str, &'a [[f64; 2]]),
    /// An integer per particle (flags, body ids).
    Int(&'a str, &'a [i32]),
}

fn encode(bytes: &[u8]) -> String {
    // VTK's inline binary format: a UInt32 byte count, then the data, base64 encoded.
    let mut buf = Vec::with_capacity(4 + bytes.len());
    buf.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
    buf.extend_from_slice(bytes);
    STANDARD.encode(buf)
}

fn f64s(v: impl Iterator<Item = f64>) -> String {
    encode(&v.flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>())
}

/// The text of a `.vtu` file with points `x` (z = 0) and the given fields.
pub fn vtu_string(x: &[[f64; 2]], fields: &[Field]) -> String {
    let n = x.len();
    let mut s = String::new();
    let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        s,
        r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt32">"#
    );
    let _ = writeln!(s, r#"<UnstructuredGrid><Piece NumberOfPoints="{n}" NumberOfCells="{n}">"#);
    let _ = writeln!(s, "<PointData>");
    for f in fields {
        match f {
            Field::Scalar(name, v) => {
                assert_eq!(v.len(), n, "field {name} has the wrong length");
                let _ = writeln!(
                    s,
                    r#"<DataArray type="Float64" Name="{name}" format="binary">{}</DataArray>"#,
                    f64s(v.iter().copied())
                );
            }
            Field::Vector(name, v) => {
                assert_eq!(v.len(), n, "field {name} has the wrong length");
                let data = f64s(v.iter().flat_map(|p| [p[0], p[1], 0.0]));
                let _ = writeln!(
                    s,
                    r#"<DataArray type="Float64" Name="{name}" NumberOfComponents="3" format="binary">{data}</DataArray>"#
                );
            }
            Field::Int(name, v) => {
                assert_eq!(v.len(), n, "field {name} has the wrong length");
                let data = encode(&v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>());
                let _ = writeln!(s, r#"<DataArray type="Int32" Name="{name}" format="binary">{data}</DataArray>"#);
            }
        }
    }
    let _ = writeln!(s, "</PointData>");
    let pts = f64s(x.iter().flat_map(|p| [p[0], p[1], 0.0]));
    let _ = writeln!(
        s,
        r#"<Points><DataArray type="Float64" NumberOfComponents="3" format="binary">{pts}</DataArray></Points>"#
    );
    let conn = encode(&(0..n as i64).flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>());
    let offs = encode(&(1..=n as i64).flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>());
    let types = encode(&vec![1u8; n]);
    let _ = writeln!(s, "<Cells>");
    let _ = writeln!(s, r#"<DataArray type="Int64" Name="connectivity" format="binary">{conn}</DataArray>"#);
    let _ = writeln!(s, r#"<DataArray type="Int64" Name="offsets" format="binary">{offs}</DataArray>"#);
    let _ = writeln!(s, r#"<DataArray type="UInt8" Name="types" format="binary">{types}</DataArray>"#);
    let _ = writeln!(s, "</Cells>");
    let _ = writeln!(s, "</Piece></UnstructuredGrid></VTKFile>");
    s
}

/// Named per-particle values: (name, one value per particle).
pub type NamedFields = Vec<(String, Vec<f64>)>;

/// The points and scalar fields of a `.vtu` file written by [`vtu_string`]:
/// (points (x, y), [(name, values)]); vector fields are skipped. Errors name what is
/// missing.
pub fn read_vtu(text: &str) -> Result<(Vec<[f64; 2]>, NamedFields), String> {
    let decode = |b64: &str| -> Result<Vec<u8>, String> {
        let bytes = STANDARD.decode(b64.trim()).map_err(|e| format!("bad base64: {e}"))?;
        if bytes.len() < 4 {
            return Err("a data array without its byte count".into());
        }
        let n = u32::from_le_bytes(bytes[..4].try_into().expect("4 bytes")) as usize;
        bytes.get(4..4 + n).map(<[u8]>::to_vec).ok_or_else(|| "a data array shorter than its byte count".to_string())
    };
    let as_f64 =
        |b: &[u8]| -> Vec<f64> { b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8"))).collect() };
    let as_i32 = |b: &[u8]| -> Vec<f64> {
        b.chunks_exact(4).map(|c| i32::from_le_bytes(c.try_into().expect("4")) as f64).collect()
    };
    let mut fields = Vec::new();
    let mut points = None;
    let mut rest = text;
    while let Some(start) = rest.find("<DataArray ") {
        let tag_end = rest[start..].find('>').ok_or("an unclosed DataArray tag")? + start;
        let tag = &rest[start..tag_end];
        let body_end = rest[tag_end..].find("</DataArray>").ok_or("a DataArray without its end")? + tag_end;
        let body = &rest[tag_end + 1..body_end];
        let attr = |a: &str| tag.split(&format!("{a}=\"")).nth(1).and_then(|s| s.split('"').next());
        let comps = attr("NumberOfComponents").unwrap_or("1");
        match (attr("Name"), attr("type"), comps) {
            (None, Some("Float64"), "3") => {
                let v = as_f64(&decode(body)?);
                points = Some(v.chunks_exact(3).map(|c| [c[0], c[1]]).collect::<Vec<_>>());
            }
            (Some(name), Some("Float64"), "1") => fields.push((name.to_string(), as_f64(&decode(body)?))),
            (Some(name), Some("Int32"), "1") => fields.push((name.to_string(), as_i32(&decode(body)?))),
            _ => {}
        }
        rest = &rest[body_end..];
    }
    Ok((points.ok_or("no points")?, fields))
}

/// Writes `text` to `path` atomically: a temporary file beside it, fsync, rename.
pub fn write_atomic(path: &Path, text: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!("{}.tmp", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// A series of `.vtu` frames in a directory, with the `.pvd` collection rewritten after
/// every frame so that a run stopped at any point leaves a valid series.
pub struct VtuSeries {
    dir: PathBuf,
    stem: String,
    frames: Vec<(f64, String)>,
}

impl VtuSeries {
    /// A series `DIR/STEM_NNNNNN.vtu` listed in `DIR/STEM.pvd`.
    pub fn new(dir: &Path, stem: &str) -> Self {
        Self { dir: dir.to_path_buf(), stem: stem.to_string(), frames: Vec::new() }
    }

    /// A series that continues after `frames` (time, file name) already written.
    pub fn resume(dir: &Path, stem: &str, frames: Vec<(f64, String)>) -> Self {
        Self { dir: dir.to_path_buf(), stem: stem.to_string(), frames }
    }

    /// The frames written so far: (time \[s\], file name).
    pub fn frames(&self) -> &[(f64, String)] {
        &self.frames
    }

    /// Frames written so far.
    pub fn len(&self) -> usize {
        self.frames.len()
    }
    /// True when no frame has been written.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Writes one frame at time `t` \[s\].
    pub fn write(&mut self, t: f64, x: &[[f64; 2]], fields: &[Field]) -> std::io::Result<PathBuf> {
        let name = format!("{}_{:06}.vtu", self.stem, self.frames.len());
        let path = self.dir.join(&name);
        write_atomic(&path, vtu_string(x, fields).as_bytes())?;
        self.frames.push((t, name));
        let mut pvd =
            String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n");
        for (t, f) in &self.frames {
            let _ = writeln!(pvd, r#"<DataSet timestep="{t:e}" part="0" file="{f}"/>"#);
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        write_atomic(&self.dir.join(format!("{}.pvd", self.stem)), pvd.as_bytes())?;
        Ok(path)
    }
}

/// Writes a solid's current state as one frame of `series`: velocity, density, pressure,
/// von Mises stress, plastic strain, temperature, id and flags.
pub fn write_solid(series: &mut VtuSeries, solid: &crate::solid::Solid) -> std::io::Result<PathBuf> {
    let p = &solid.p;
    let el = solid.material.elastic;
    let x: Vec<[f64; 2]> = p.x.iter().map(|v| [v.x, v.y]).collect();
    let v: Vec<[f64; 2]> = p.v.iter().map(|v| [v.x, v.y]).collect();
    let pressure: Vec<f64> = p.rho.iter().map(|&r| el.pressure(r)).collect();
    let vm: Vec<f64> = p.s.iter().map(|s| s.von_mises()).collect();
    let id: Vec<i32> = p.id.iter().map(|&i| i as i32).collect();
    let fl: Vec<i32> = p.flags.iter().map(|&f| f as i32).collect();
    series.write(
        solid.time,
        &x,
        &[
            Field::Vector("velocity", &v),
            Field::Scalar("density", &p.rho),
            Field::Scalar("pressure", &pressure),
            Field::Scalar("von_mises", &vm),
            Field::Scalar("plastic_strain", &p.eps_p),
            Field::Scalar("temperature", &p.temp),
            Field::Int("id", &id),
            Field::Int("flags", &fl),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtu_has_the_declared_sizes_and_decodes() {
        let x = [[0.0, 0.0], [1.0, 2.0], [3.0, -1.0]];
        let t = [300.0, 310.0, 320.0];
        let s = vtu_string(&x, &[Field::Scalar("temperature", &t), Field::Int("body", &[0, 0, 1])]);
        assert!(s.contains(r#"NumberOfPoints="3""#));
        // Decode the temperature array back.
        let start = s.find(r#"Name="temperature" format="binary">"#).unwrap();
        let rest = &s[start..];
        let b = rest.find('>').unwrap() + 1;
        let e = rest.find("</DataArray>").unwrap();
        let bytes = STANDARD.decode(&rest[b..e]).unwrap();
        assert_eq!(u32::from_le_bytes(bytes[..4].try_into().unwrap()), 24);
        let v: Vec<f64> = bytes[4..].chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
        assert_eq!(v, t);
        let (pts, fields) = read_vtu(&s).unwrap();
        assert_eq!(pts, x);
        assert_eq!(fields, vec![("temperature".to_string(), t.to_vec()), ("body".to_string(), vec![0.0, 0.0, 1.0])]);
    }
}
