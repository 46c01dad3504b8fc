//! The saved-state buffer: little-endian, versioned, tied to its case, checksummed.
//!
//! Layout (format 3; format 1 had no p_α, format 2 no wall work): magic `ISPHSTAT`, u32 format, u64 case fingerprint, u32 dimension,
//! u64 particle count, u64 body count, f64 time, u64 solver steps, u64 coupling steps,
//! f64 ν_T max, u64 lost particles, f64 the walls' work on the fluid, then per particle: position, velocity (D f64 each), ρ, p, p_α, ρ_ref (f64),
//! kind (u8), body (u16), id (u32), free-surface flag (u8); per body: load (6 f64) and
//! motion (13 f64); last a u64 FNV-1a checksum of everything before it.

use crate::{ComponentError, RigidMotion};
use isph_case::LoadedCase;
use isph_core::{BodyLoad, Kind, State};
use nalgebra::SVector;

const MAGIC: &[u8; 8] = b"ISPHSTAT";
/// Format version of the buffer; bumped whenever the layout or meaning changes.
pub(crate) const FORMAT: u32 = 3;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Fingerprint of everything in a case that shapes the state: the case without its end
/// time, outputs and plugins (so a restored run may go further or write elsewhere).
pub(crate) fn fingerprint(case: &LoadedCase) -> u64 {
    let mut c = case.case.clone();
    c.time.end = 0.0;
    c.output = Default::default();
    c.plugins.clear();
    let text = toml::to_string(&c).unwrap_or_default();
    fnv1a(text.as_bytes())
}

struct W(Vec<u8>);
impl W {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

struct R<'a> {
    b: &'a [u8],
    at: usize,
}
impl R<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], ComponentError> {
        if self.at + n > self.b.len() {
            return Err(ComponentError::State("buffer is truncated".into()));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, ComponentError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, ComponentError> {
        Ok(u16::from_le_bytes(
            self.take(2)?.try_into().expect("2 bytes"),
        ))
    }
    fn u32(&mut self) -> Result<u32, ComponentError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn u64(&mut self) -> Result<u64, ComponentError> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, ComponentError> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
}

pub(crate) fn encode<const D: usize>(
    st: &State<D>,
    poses: &[RigidMotion],
    steps: u64,
    fp: u64,
) -> Vec<u8> {
    let p = &st.particles;
    let mut w = W(Vec::with_capacity(64 + p.len() * (2 * D * 8 + 40)));
    w.0.extend_from_slice(MAGIC);
    w.u32(FORMAT);
    w.u64(fp);
    w.u32(D as u32);
    w.u64(p.len() as u64);
    w.u64(poses.len() as u64);
    w.f64(st.time);
    w.u64(st.step);
    w.u64(steps);
    w.f64(st.nu_t_max);
    w.u64(st.n_lost);
    w.f64(st.wall_work);
    for i in 0..p.len() {
        p.pos[i].iter().for_each(|v| w.f64(*v));
        p.vel[i].iter().for_each(|v| w.f64(*v));
        w.f64(p.rho[i]);
        w.f64(p.p[i]);
        w.f64(p.p_alpha[i]);
        w.f64(p.rho_ref[i]);
        w.u8(p.kind[i] as u8);
        w.u16(p.body[i]);
        w.u32(p.id[i]);
        w.u8(p.free_surface[i] as u8);
    }
    for (l, m) in st.loads.iter().zip(poses) {
        l.force.iter().chain(&l.moment).for_each(|v| w.f64(*v));
        m.position
            .iter()
            .chain(&m.orientation)
            .chain(&m.velocity)
            .chain(&m.angular_velocity)
            .for_each(|v| w.f64(*v));
    }
    let sum = fnv1a(&w.0);
    w.u64(sum);
    w.0
}

pub(crate) fn decode<const D: usize>(
    buf: &[u8],
    template: &State<D>,
    n_bodies: usize,
    fp: u64,
) -> Result<(State<D>, Vec<RigidMotion>, u64), ComponentError> {
    let bad = |m: String| Err(ComponentError::State(m));
    if buf.len() < 8 + 4 + 8 || &buf[..8] != MAGIC {
        return bad("not an isph state buffer (bad magic)".into());
    }
    let mut r = R { b: buf, at: 8 };
    let format = r.u32()?;
    if format != FORMAT {
        return bad(format!(
            "buffer has state format {format}, this build reads format {FORMAT}"
        ));
    }
    let (body, sum) = buf.split_at(buf.len() - 8);
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return bad("checksum mismatch (corrupted buffer)".into());
    }
    if r.u64()? != fp {
        return bad("buffer was saved from a different case".into());
    }
    let dim = r.u32()? as usize;
    if dim != D {
        return bad(format!("buffer is {dim}D, the component is {D}D"));
    }
    let n = r.u64()? as usize;
    let nb = r.u64()? as usize;
    if nb != n_bodies {
        return bad(format!("buffer has {nb} bodies, the case {n_bodies}"));
    }
    let mut st = template.clone();
    st.time = r.f64()?;
    st.step = r.u64()?;
    let steps = r.u64()?;
    st.nu_t_max = r.f64()?;
    st.n_lost = r.u64()?;
    st.wall_work = r.f64()?;
    let total = template.particles.len() as u64 + template.n_lost;
    if n as u64 + st.n_lost != total {
        return bad(format!(
            "buffer has {n} particles and {} lost, the case {total} in all",
            st.n_lost
        ));
    }
    let p = &mut st.particles;
    p.truncate(0);
    for _ in 0..n {
        let mut x = SVector::<f64, D>::zeros();
        for k in 0..D {
            x[k] = r.f64()?;
        }
        let mut u = SVector::<f64, D>::zeros();
        for k in 0..D {
            u[k] = r.f64()?;
        }
        p.pos.push(x);
        p.vel.push(u);
        p.rho.push(r.f64()?);
        p.p.push(r.f64()?);
        p.p_alpha.push(r.f64()?);
        p.rho_ref.push(r.f64()?);
        p.kind.push(match r.u8()? {
            0 => Kind::Fluid,
            1 => Kind::Wall,
            k => return bad(format!("unknown particle kind {k}")),
        });
        p.body.push(r.u16()?);
        p.id.push(r.u32()?);
        p.free_surface.push(r.u8()? != 0);
    }
    let mut poses = Vec::with_capacity(nb);
    for b in 0..nb {
        let mut l = BodyLoad::default();
        for a in 0..3 {
            l.force[a] = r.f64()?;
        }
        for a in 0..3 {
            l.moment[a] = r.f64()?;
        }
        st.loads[b] = l;
        let mut v = [0.0; 13];
        for x in v.iter_mut() {
            *x = r.f64()?;
        }
        poses.push(RigidMotion {
            position: [v[0], v[1], v[2]],
            orientation: [v[3], v[4], v[5], v[6]],
            velocity: [v[7], v[8], v[9]],
            angular_velocity: [v[10], v[11], v[12]],
        });
    }
    if r.at != buf.len() - 8 {
        return bad("buffer has trailing bytes".into());
    }
    Ok((st, poses, steps))
}
