//! ParaView output: per frame, `grains_<step>.vtp` (each grain a polygon) and
//! `contacts_<step>.vtp` (each contact a line between the two grain centres), VTK XML
//! PolyData with its arrays appended in binary, zlib-compressed in blocks of 32 KiB
//! (`header_type="UInt64"`, `vtkZLibDataCompressor`, the layout of VTK's own writer, read by
//! ParaView and VTK); and `polydem.pvd`, the time collection (part 0 the grains, part 1 the
//! contacts, `timestep` the simulated time in s), rewritten after every frame so an
//! interrupted run leaves a valid collection.
//!
//! Cell data of the grains: `id` (Int32), `wall` (UInt8, 1 for wall grains), `velocity`
//! (m/s, 3 components, z = 0), `angular_velocity` (rad/s), `rotation` (accumulated since
//! shearing began, rad), `contacts` (Int32). Of the contacts: `f_n`, `f_t` (N, on `j`),
//! `id_i`, `id_j`. Points are metres, z = 0. The files are for viewing and measuring in
//! ParaView: points and floating-point arrays are Float32 (the state rounded to 7 significant
//! digits, as the Rerun recording draws it), ids, counts and indices Int32; the exact state
//! is in the checkpoint and `packing_end.json`.

use bevy_ecs::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::frame::{Frame, FrameQuery};
use super::{RecordError, RecordStats, frame_due};

/// Name of the time collection in the output directory.
pub const COLLECTION: &str = "polydem.pvd";

/// The VTK writer resource: while it exists, [`write_vtk`] writes a frame every `every` steps.
#[derive(Resource, Debug)]
pub struct VtkWriter {
    dir: PathBuf,
    every: u64,
    /// `(simulated time s, grains file, contacts file)` of the frames so far.
    frames: Vec<(f64, String, String)>,
    stats: RecordStats,
    error: Option<String>,
}

impl VtkWriter {
    /// Create the directory; frames every `every` steps.
    pub fn create(dir: &Path, every: u64) -> Result<Self, RecordError> {
        std::fs::create_dir_all(dir).map_err(|e| RecordError::at(dir, e))?;
        let stats = RecordStats { path: dir.display().to_string(), ..RecordStats::default() };
        Ok(Self { dir: dir.to_path_buf(), every: every.max(1), frames: Vec::new(), stats, error: None })
    }

    /// Write the collection a last time; the statistics (bytes of all files written).
    pub fn finish(mut self) -> Result<RecordStats, RecordError> {
        let t0 = Instant::now();
        self.write_collection();
        self.stats.bytes += std::fs::metadata(self.dir.join(COLLECTION)).map_or(0, |m| m.len());
        self.stats.finish_seconds = t0.elapsed().as_secs_f64();
        match self.error {
            Some(e) => Err(RecordError(e)),
            None => Ok(self.stats),
        }
    }

    /// Write `name` atomically (temporary file, then rename); frame files count in the size.
    fn write(&mut self, name: &str, text: &[u8]) -> bool {
        let path = self.dir.join(name);
        let tmp = self.dir.join(format!(".{name}.tmp"));
        match std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, &path)) {
            Ok(()) => {
                if name != COLLECTION {
                    self.stats.bytes += text.len() as u64;
                }
                true
            }
            Err(e) => {
                self.error.get_or_insert_with(|| format!("{}: {e}", path.display()));
                false
            }
        }
    }

    fn write_collection(&mut self) {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, g, c) in &self.frames {
            let _ = writeln!(s, "    <DataSet timestep=\"{t}\" part=\"0\" file=\"{g}\"/>");
            let _ = writeln!(s, "    <DataSet timestep=\"{t}\" part=\"1\" file=\"{c}\"/>");
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        self.write(COLLECTION, s.as_bytes());
    }
}

/// A number type of a VTK data array: its type name and little-endian bytes.
trait Scalar: Copy {
    const VTK: &'static str;
    fn put(self, out: &mut Vec<u8>);
}

macro_rules! scalar {
    ($($t:ty => $name:literal),*) => {$(
        impl Scalar for $t {
            const VTK: &'static str = $name;
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}
scalar!(f32 => "Float32", i32 => "Int32", u8 => "UInt8");

/// Uncompressed size of a compression block, bytes (VTK's own default).
const BLOCK: usize = 32 * 1024;

/// A VTK XML file being written: the XML so far and the appended data its arrays point into.
struct VtkFile {
    xml: String,
    appended: Vec<u8>,
    raw: Vec<u8>,
}

impl VtkFile {
    /// The header of a PolyData piece with these counts.
    fn poly_data(points: usize, lines: usize, polys: usize) -> Self {
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n",
        );
        let _ = writeln!(
            xml,
            "  <PolyData>\n    <Piece NumberOfPoints=\"{points}\" NumberOfVerts=\"0\" NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"{polys}\">"
        );
        Self { xml, appended: Vec::new(), raw: Vec::new() }
    }

    /// A data array: its element in the XML, its values compressed into the appended data
    /// (the header `[blocks, block size, size of a partial last block, compressed sizes…]`
    /// as UInt64, then the zlib streams of the blocks).
    fn array<T: Scalar>(&mut self, name: &str, comps: usize, values: impl Iterator<Item = T>) {
        let _ = writeln!(
            self.xml,
            "        <DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{}\"/>",
            T::VTK,
            self.appended.len()
        );
        self.raw.clear();
        values.for_each(|v| v.put(&mut self.raw));
        let blocks: Vec<Vec<u8>> = self.raw.chunks(BLOCK).map(deflate).collect();
        for word in [blocks.len(), BLOCK, self.raw.len() % BLOCK] {
            self.appended.extend_from_slice(&(word as u64).to_le_bytes());
        }
        for b in &blocks {
            self.appended.extend_from_slice(&(b.len() as u64).to_le_bytes());
        }
        blocks.iter().for_each(|b| self.appended.extend_from_slice(b));
    }

    fn points(&mut self, xy: impl Iterator<Item = glam::DVec2>) {
        self.xml.push_str("      <Points>\n");
        self.array("points", 3, xy.flat_map(|p| [p.x as f32, p.y as f32, 0.0]));
        self.xml.push_str("      </Points>\n");
    }

    /// The whole file: the XML, then the appended data (raw bytes after an underscore).
    fn finish(mut self) -> Vec<u8> {
        self.xml.push_str("      </CellData>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _");
        let mut out = self.xml.into_bytes();
        out.extend_from_slice(&self.appended);
        out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
        out
    }
}

/// One block, zlib-compressed.
fn deflate(block: &[u8]) -> Vec<u8> {
    use std::io::Write as _;
    let mut z = flate2::write::ZlibEncoder::new(Vec::with_capacity(block.len() / 2), flate2::Compression::fast());
    z.write_all(block).expect("writing to memory");
    z.finish().expect("writing to memory")
}

/// Indices as VTK's Int32 (a frame has far fewer than 2³¹ points).
fn int32(values: impl Iterator<Item = usize>) -> impl Iterator<Item = i32> {
    values.map(|v| i32::try_from(v).expect("fewer than 2^31 points"))
}

/// The grains of a frame as VTK PolyData.
pub fn grains_vtp(frame: &Frame) -> Vec<u8> {
    let n = frame.grains.len();
    let mut f = VtkFile::poly_data(frame.vertices.len(), 0, n);
    f.points(frame.vertices.iter().copied());
    f.xml.push_str("      <Polys>\n");
    f.array("connectivity", 1, int32(0..frame.vertices.len()));
    f.array("offsets", 1, int32(frame.vertex_start[1..].iter().copied()));
    f.xml.push_str("      </Polys>\n      <CellData Scalars=\"id\" Vectors=\"velocity\">\n");
    let g = &frame.grains;
    f.array("id", 1, int32(g.iter().map(|g| g.id as usize)));
    f.array("wall", 1, g.iter().map(|g| g.wall as u8));
    f.array("velocity", 3, g.iter().flat_map(|g| [g.velocity.x as f32, g.velocity.y as f32, 0.0]));
    f.array("angular_velocity", 1, g.iter().map(|g| g.angular_velocity as f32));
    f.array("rotation", 1, g.iter().map(|g| g.rotation as f32));
    f.array("contacts", 1, int32(g.iter().map(|g| g.contacts as usize)));
    f.finish()
}

/// The contacts of a frame as VTK PolyData: one line per contact.
pub fn contacts_vtp(frame: &Frame) -> Vec<u8> {
    let n = frame.contacts.len();
    let mut f = VtkFile::poly_data(2 * n, n, 0);
    f.points(frame.contacts.iter().flat_map(|c| [c.a, c.b]));
    f.xml.push_str("      <Lines>\n");
    f.array("connectivity", 1, int32(0..2 * n));
    f.array("offsets", 1, int32((1..=n).map(|k| 2 * k)));
    f.xml.push_str("      </Lines>\n      <CellData Scalars=\"f_n\">\n");
    let c = &frame.contacts;
    f.array("f_n", 1, c.iter().map(|c| c.normal as f32));
    f.array("f_t", 1, c.iter().map(|c| c.tangential as f32));
    f.array("id_i", 1, int32(c.iter().map(|c| frame.grains[c.i].id as usize)));
    f.array("id_j", 1, int32(c.iter().map(|c| frame.grains[c.j].id as usize)));
    f.finish()
}

/// The VTK system (in `StepSet::Output`, only while [`VtkWriter`] exists).
pub fn write_vtk(fq: FrameQuery, mut w: ResMut<VtkWriter>, mut frame: Local<Frame>) {
    if !frame_due(fq.clock.step, w.every) || w.error.is_some() {
        return;
    }
    let t0 = Instant::now();
    fq.gather(&mut frame);
    let (g, c) = (format!("grains_{:010}.vtp", frame.step), format!("contacts_{:010}.vtp", frame.step));
    if w.write(&g, &grains_vtp(&frame)) && w.write(&c, &contacts_vtp(&frame)) {
        w.frames.push((frame.time, g, c));
        w.write_collection();
        w.stats.frames += 1;
    }
    w.stats.log_seconds += t0.elapsed().as_secs_f64();
}
