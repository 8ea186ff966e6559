//! The domain values that travel along links: how each is hashed, summarised and shown as JSON.

use heliform_graph::{Data, Hasher};
use serde_json::{json, Value as Json};

use std::sync::{Arc, Mutex, PoisonError};

use crate::kernels::climate::epw::{Timestamps, Weather};
use crate::kernels::climate::sky::{DiffuseSkies, SkySubdivision, WeatherSky};
use crate::kernels::climate::time::format_iso8601_utc;
use crate::kernels::form::relax::{Behaviour, EdgeLift, SunAttraction, SunRays};
use crate::kernels::geometry::mesh::{Field, Mesh};
use crate::kernels::site::footprint::Footprint;
use crate::kernels::site::supports::Supports;

pub const FOOTPRINT: &str = "Footprint";
pub const MESH: &str = "Mesh";
pub const SUPPORTS: &str = "Supports";
pub const WEATHER: &str = "Weather";
pub const SUN_PATH: &str = "SunPath";

fn hash_f64s(h: &mut Hasher, values: &[f64]) {
    for v in values {
        h.update(&v.to_bits().to_le_bytes());
    }
}

fn first_non_finite(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

impl Data for Footprint {
    fn type_name(&self) -> &'static str {
        FOOTPRINT
    }
    fn hash_content(&self, h: &mut Hasher) {
        hash_f64s(h, self.corners.as_flattened());
        hash_f64s(h, &[self.orientation_deg]);
    }
    fn summary(&self) -> Json {
        json!({ "type": FOOTPRINT, "corners": self.corners.len(), "area_m2": self.area(), "perimeter_m": self.perimeter() })
    }
    fn to_json(&self) -> Json {
        json!({ "corners": self.corners, "orientation_deg": self.orientation_deg, "area_m2": self.area() })
    }
}

fn hash_fields(h: &mut Hasher, fields: &std::collections::BTreeMap<String, Field>) {
    for (name, f) in fields {
        h.update(name.as_bytes());
        h.update(&[0]);
        h.update(f.unit.as_bytes());
        h.update(&(f.components as u64).to_le_bytes());
        hash_f64s(h, &f.values);
    }
}

fn field_summary(fields: &std::collections::BTreeMap<String, Field>) -> Json {
    let map: serde_json::Map<String, Json> = fields
        .iter()
        .map(|(name, f)| {
            let (lo, hi) = f
                .values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            (
                name.clone(),
                json!({ "components": f.components, "unit": f.unit, "min": lo, "max": hi }),
            )
        })
        .collect();
    Json::Object(map)
}

impl Data for Mesh {
    fn type_name(&self) -> &'static str {
        MESH
    }
    fn hash_content(&self, h: &mut Hasher) {
        hash_f64s(h, self.vertices.as_flattened());
        for i in self.face_offsets().iter().chain(self.face_indices()) {
            h.update(&i.to_le_bytes());
        }
        h.update(b"vertex fields");
        hash_fields(h, &self.vertex_fields);
        h.update(b"face fields");
        hash_fields(h, &self.face_fields);
    }
    fn summary(&self) -> Json {
        let bounds = self
            .bounds()
            .map(|(lo, hi)| json!({ "min": lo, "max": hi }));
        json!({
            "type": MESH, "vertices": self.vertex_count(), "faces": self.face_count(),
            "area_m2": self.area(), "bounds_m": bounds,
            "vertex_fields": field_summary(&self.vertex_fields), "face_fields": field_summary(&self.face_fields),
        })
    }
    fn to_json(&self) -> Json {
        let faces: Vec<&[u32]> = self.faces().collect();
        let fields = |fs: &std::collections::BTreeMap<String, Field>| -> Json {
            fs.iter()
                .map(|(n, f)| {
                    (
                        n.clone(),
                        json!({ "components": f.components, "unit": f.unit, "values": f.values }),
                    )
                })
                .collect::<serde_json::Map<_, _>>()
                .into()
        };
        json!({ "vertices": self.vertices, "faces": faces, "vertex_fields": fields(&self.vertex_fields), "face_fields": fields(&self.face_fields) })
    }
    fn check_finite(&self) -> Result<(), String> {
        if let Some(i) = first_non_finite(self.vertices.as_flattened()) {
            return Err(format!("vertex {} has a non-finite coordinate", i / 3));
        }
        for (name, f) in self.vertex_fields.iter().chain(&self.face_fields) {
            if let Some(i) = first_non_finite(&f.values) {
                return Err(format!("field `{name}` value {i} is {}", f.values[i]));
            }
        }
        Ok(())
    }
}

impl Data for Supports {
    fn type_name(&self) -> &'static str {
        SUPPORTS
    }
    fn hash_content(&self, h: &mut Hasher) {
        for (v, fix) in &self.entries {
            h.update(&v.to_le_bytes());
            h.update(&[fix
                .as_array()
                .iter()
                .fold(0u8, |acc, &b| acc << 1 | b as u8)]);
        }
    }
    fn summary(&self) -> Json {
        json!({ "type": SUPPORTS, "count": self.entries.len(), "vertices": self.entries.iter().map(|e| e.0).take(32).collect::<Vec<_>>() })
    }
    fn to_json(&self) -> Json {
        let names = ["ux", "uy", "uz", "rx", "ry", "rz"];
        let entries: Vec<Json> = self
            .entries
            .iter()
            .map(|(v, fix)| {
                let fixed: Vec<&str> = fix
                    .as_array()
                    .iter()
                    .zip(names)
                    .filter(|(b, _)| **b)
                    .map(|(_, n)| n)
                    .collect();
                json!({ "vertex": v, "fix": fixed })
            })
            .collect();
        Json::Array(entries)
    }
}

/// A parsed weather file, with how its clock is to be read.
#[derive(Debug)]
pub struct WeatherData {
    pub weather: Weather,
    pub timestamps: Timestamps,
    /// The file's name, for messages.
    pub source: String,
    /// The hourly skies derived from the weather, computed by the first analysis that needs
    /// them; not part of the value's content (see [`WeatherSkies`]).
    pub skies: WeatherSkies,
}

/// The weather's hourly sun and Perez diffuse skies (by subdivision and Perez samples), each
/// computed by the first node that asks and then kept with the weather value, so they live as
/// long as the engine keeps the Weather node's output: every Radiation reading the same weather,
/// in one run and in every alternative of a design loop, shares one computation. They are
/// derived from the value's content alone (the records, the location, `timestamps`), so the
/// value's hash leaves them out. Readers that arrive while an entry is still being computed
/// compute it too (the same numbers); the first stored is kept.
#[derive(Debug, Default)]
pub struct WeatherSkies {
    sun: Slot<WeatherSky>,
    diffuse: Mutex<Vec<DiffuseEntry>>,
}

/// One discretisation's diffuse skies: (subdivision, Perez samples) and its slot.
type DiffuseEntry = ((SkySubdivision, usize), Arc<Slot<DiffuseSkies>>);

/// One derived value, computed once (a failed or cancelled computation leaves it empty).
#[derive(Debug)]
struct Slot<T>(Mutex<Option<Arc<T>>>);

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Slot(Mutex::new(None))
    }
}

impl<T> Slot<T> {
    fn get_or_compute<E>(&self, compute: impl FnOnce() -> Result<T, E>) -> Result<Arc<T>, E> {
        let lock = || self.0.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(v) = lock().as_ref() {
            return Ok(v.clone());
        }
        // Computed without the lock held: the computation may run rayon jobs, and a thread
        // waiting for them may take up another reader of this slot, which would wait for a
        // lock its own thread holds. Readers arriving together may each compute; the first
        // stored is kept (the numbers are the same).
        let v = Arc::new(compute()?);
        Ok(lock().get_or_insert(v).clone())
    }
}

impl WeatherSkies {
    /// The hourly sun and irradiation columns, from `compute` the first time.
    pub fn sun<E>(
        &self,
        compute: impl FnOnce() -> Result<WeatherSky, E>,
    ) -> Result<Arc<WeatherSky>, E> {
        self.sun.get_or_compute(compute)
    }

    /// The diffuse skies of `subdivision` with `perez_samples`, from `compute` the first time.
    pub fn diffuse<E>(
        &self,
        subdivision: SkySubdivision,
        perez_samples: usize,
        compute: impl FnOnce() -> Result<DiffuseSkies, E>,
    ) -> Result<Arc<DiffuseSkies>, E> {
        let slot = {
            let mut entries = self.diffuse.lock().unwrap_or_else(PoisonError::into_inner);
            let key = (subdivision, perez_samples);
            match entries.iter().find(|(k, _)| *k == key) {
                Some((_, s)) => s.clone(),
                None => {
                    let s = Arc::new(Slot::default());
                    entries.push((key, s.clone()));
                    s
                }
            }
        };
        slot.get_or_compute(compute)
    }
}

impl WeatherData {
    /// Annual (whole-file) sum of a column in kWh/m2, from Wh/m2 per interval.
    pub fn sum_kwh_m2(values: &[f64]) -> f64 {
        values.iter().filter(|v| v.is_finite()).sum::<f64>() / 1000.0
    }
}

impl Data for WeatherData {
    fn type_name(&self) -> &'static str {
        WEATHER
    }
    fn hash_content(&self, h: &mut Hasher) {
        let l = &self.weather.location;
        for s in [&l.city, &l.region, &l.country, &l.source, &l.wmo] {
            h.update(s.as_bytes());
            h.update(&[0]);
        }
        hash_f64s(
            h,
            &[
                l.latitude_deg,
                l.longitude_deg,
                l.utc_offset_h,
                l.elevation_m,
            ],
        );
        h.update(&[matches!(self.timestamps, Timestamps::Utc) as u8]);
        let r = &self.weather.records;
        for i in 0..r.len() {
            h.update(&r.year[i].to_le_bytes());
            h.update(&[r.month[i], r.day[i], r.hour[i], r.minute[i]]);
        }
        for (_, col) in r.columns() {
            hash_f64s(h, &col.values);
        }
    }
    fn summary(&self) -> Json {
        let l = &self.weather.location;
        let r = &self.weather.records;
        let missing: serde_json::Map<String, Json> = self
            .weather
            .missing_summary()
            .into_iter()
            .filter(|c| c.missing > 0)
            .map(|c| (c.key.to_string(), json!(c.missing)))
            .collect();
        json!({
            "type": WEATHER, "source": self.source, "city": l.city, "country": l.country,
            "latitude_deg": l.latitude_deg, "longitude_deg": l.longitude_deg, "utc_offset_h": l.utc_offset_h,
            "elevation_m": l.elevation_m, "timestamps": if matches!(self.timestamps, Timestamps::Utc) { "utc" } else { "local" },
            "rows": r.len(),
            "global_horizontal_kwh_m2": Self::sum_kwh_m2(&r.global_horizontal_wh_m2.values),
            "direct_normal_kwh_m2": Self::sum_kwh_m2(&r.direct_normal_wh_m2.values),
            "diffuse_horizontal_kwh_m2": Self::sum_kwh_m2(&r.diffuse_horizontal_wh_m2.values),
            "missing_values": missing,
        })
    }
    fn to_json(&self) -> Json {
        let r = &self.weather.records;
        let mut columns = serde_json::Map::new();
        for (name, col) in r.columns() {
            // Missing values are null, never a number.
            let values: Vec<Json> = col
                .values
                .iter()
                .map(|v| if v.is_finite() { json!(v) } else { Json::Null })
                .collect();
            columns.insert(name.to_string(), Json::Array(values));
        }
        let mut out = self.summary();
        out["year"] = json!(r.year);
        out["month"] = json!(r.month);
        out["day"] = json!(r.day);
        out["hour"] = json!(r.hour);
        out["columns"] = Json::Object(columns);
        out
    }
}

/// Sun positions for a list of instants, with the weather's irradiation when it came from one.
#[derive(Debug, Clone, PartialEq)]
pub struct SunPath {
    pub algorithm: &'static str,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Local standard time minus UTC of the period the path was made for, hours.
    pub utc_offset_h: f64,
    /// UTC instants, seconds since 1970-01-01T00:00:00Z.
    pub time_utc_s: Vec<f64>,
    /// Apparent (refracted) topocentric zenith, degrees.
    pub zenith_deg: Vec<f64>,
    pub altitude_deg: Vec<f64>,
    /// Clockwise from north, degrees.
    pub azimuth_deg: Vec<f64>,
    /// Unit vector toward the sun in the model frame (x east, y north, z up).
    pub direction: Vec<[f64; 3]>,
    /// That hour's irradiation from the weather file, Wh/m2 (empty without weather).
    pub direct_normal_wh_m2: Vec<f64>,
    pub diffuse_horizontal_wh_m2: Vec<f64>,
    pub global_horizontal_wh_m2: Vec<f64>,
}

impl SunPath {
    /// The positions `keep(i)` accepts, in order.
    pub fn select(&self, keep: impl Fn(usize) -> bool) -> SunPath {
        let pick =
            |v: &[f64]| -> Vec<f64> { (0..v.len()).filter(|&i| keep(i)).map(|i| v[i]).collect() };
        SunPath {
            algorithm: self.algorithm,
            latitude_deg: self.latitude_deg,
            longitude_deg: self.longitude_deg,
            utc_offset_h: self.utc_offset_h,
            time_utc_s: pick(&self.time_utc_s),
            zenith_deg: pick(&self.zenith_deg),
            altitude_deg: pick(&self.altitude_deg),
            azimuth_deg: pick(&self.azimuth_deg),
            direction: (0..self.direction.len())
                .filter(|&i| keep(i))
                .map(|i| self.direction[i])
                .collect(),
            direct_normal_wh_m2: pick(&self.direct_normal_wh_m2),
            diffuse_horizontal_wh_m2: pick(&self.diffuse_horizontal_wh_m2),
            global_horizontal_wh_m2: pick(&self.global_horizontal_wh_m2),
        }
    }

    pub fn len(&self) -> usize {
        self.time_utc_s.len()
    }
    pub fn is_empty(&self) -> bool {
        self.time_utc_s.is_empty()
    }
    pub fn has_irradiation(&self) -> bool {
        !self.direct_normal_wh_m2.is_empty()
    }
}

impl Data for SunPath {
    fn type_name(&self) -> &'static str {
        SUN_PATH
    }
    fn hash_content(&self, h: &mut Hasher) {
        h.update(self.algorithm.as_bytes());
        hash_f64s(
            h,
            &[self.latitude_deg, self.longitude_deg, self.utc_offset_h],
        );
        for v in [
            &self.time_utc_s,
            &self.zenith_deg,
            &self.azimuth_deg,
            &self.direct_normal_wh_m2,
            &self.diffuse_horizontal_wh_m2,
            &self.global_horizontal_wh_m2,
        ] {
            h.update(&(v.len() as u64).to_le_bytes());
            hash_f64s(h, v);
        }
    }
    fn summary(&self) -> Json {
        let max_alt = self
            .altitude_deg
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        json!({
            "type": SUN_PATH, "algorithm": self.algorithm, "positions": self.len(),
            "first_utc": self.time_utc_s.first().map(|&t| format_iso8601_utc(t)),
            "last_utc": self.time_utc_s.last().map(|&t| format_iso8601_utc(t)),
            "max_altitude_deg": if self.is_empty() { Json::Null } else { json!(max_alt) },
            "irradiation": self.has_irradiation(),
        })
    }
    fn to_json(&self) -> Json {
        let times: Vec<String> = self
            .time_utc_s
            .iter()
            .map(|&t| format_iso8601_utc(t))
            .collect();
        let mut out = json!({
            "algorithm": self.algorithm, "latitude_deg": self.latitude_deg, "longitude_deg": self.longitude_deg,
            "time_utc": times, "zenith_deg": self.zenith_deg, "altitude_deg": self.altitude_deg,
            "azimuth_deg": self.azimuth_deg, "direction": self.direction,
        });
        if self.has_irradiation() {
            out["direct_normal_wh_m2"] = json!(self.direct_normal_wh_m2);
            out["diffuse_horizontal_wh_m2"] = json!(self.diffuse_horizontal_wh_m2);
            out["global_horizontal_wh_m2"] = json!(self.global_horizontal_wh_m2);
        }
        out
    }
    fn check_finite(&self) -> Result<(), String> {
        for (name, v) in [
            ("zenith", &self.zenith_deg),
            ("azimuth", &self.azimuth_deg),
            ("direct normal", &self.direct_normal_wh_m2),
        ] {
            if let Some(i) = first_non_finite(v) {
                return Err(format!("{name} of position {i} is {}", v[i]));
            }
        }
        Ok(())
    }
}

pub const BEHAVIOUR: &str = "Behaviour";

/// The value on a `Behaviour` port as the relax kernel's goal object: one of the kernel's
/// behaviour types, each a `Data` of its own (the nodes make them, Relax sums them).
pub fn behaviour(v: &heliform_graph::Value) -> Option<&dyn Behaviour> {
    None.or_else(|| v.downcast::<SunAttraction>().map(|b| b as &dyn Behaviour))
        .or_else(|| v.downcast::<SunRays>().map(|b| b as &dyn Behaviour))
        .or_else(|| v.downcast::<EdgeLift>().map(|b| b as &dyn Behaviour))
}

fn hash_agents(h: &mut Hasher, agents: &Option<Vec<u32>>) {
    if let Some(agents) = agents {
        h.update(&(agents.len() as u64).to_le_bytes());
        for a in agents {
            h.update(&a.to_le_bytes());
        }
    }
}

impl Data for SunAttraction {
    fn type_name(&self) -> &'static str {
        BEHAVIOUR
    }
    fn hash_content(&self, h: &mut Hasher) {
        h.update(&[self.response as u8]);
        hash_f64s(h, self.attractors.as_flattened());
        hash_f64s(h, &[self.strength_kn, self.threshold_m, self.weight]);
        hash_agents(h, &self.agents);
    }
    fn summary(&self) -> Json {
        json!({ "type": BEHAVIOUR, "behaviour": "sun_attractors", "response": format!("{:?}", self.response), "attractors": self.attractors.len(),
                "strength_kn": self.strength_kn, "threshold_m": self.threshold_m, "weight": self.weight,
                "agents": self.agents.as_ref().map(|a| a.len()) })
    }
    fn to_json(&self) -> Json {
        let mut out = self.summary();
        out["attractor_points_m"] = json!(self.attractors);
        out
    }
    fn check_finite(&self) -> Result<(), String> {
        match first_non_finite(self.attractors.as_flattened()) {
            Some(i) => Err(format!("attractor {} is not finite", i / 3)),
            None => Ok(()),
        }
    }
}

impl Data for SunRays {
    fn type_name(&self) -> &'static str {
        BEHAVIOUR
    }
    fn hash_content(&self, h: &mut Hasher) {
        h.update(&[self.response as u8, self.exposure as u8]);
        hash_f64s(h, self.directions.as_flattened());
        hash_f64s(h, &[self.strength_kn, self.weight, self.upper_side]);
        hash_f64s(h, &self.areas_m2);
        for f in &self.faces {
            h.update(&(f.len() as u64).to_le_bytes());
            for v in f {
                h.update(&v.to_le_bytes());
            }
        }
        hash_agents(h, &self.agents);
    }
    fn summary(&self) -> Json {
        json!({ "type": BEHAVIOUR, "behaviour": "sun_rays", "response": format!("{:?}", self.response), "directions": self.directions.len(),
                "exposure": self.exposure, "strength_kn": self.strength_kn, "weight": self.weight,
                "agents": self.agents.as_ref().map(|a| a.len()) })
    }
    fn to_json(&self) -> Json {
        let mut out = self.summary();
        out["directions"] = json!(self.directions);
        out
    }
    fn check_finite(&self) -> Result<(), String> {
        match first_non_finite(self.directions.as_flattened()) {
            Some(i) => Err(format!("sun direction {} is not finite", i / 3)),
            None => Ok(()),
        }
    }
}

impl Data for EdgeLift {
    fn type_name(&self) -> &'static str {
        BEHAVIOUR
    }
    fn hash_content(&self, h: &mut Hasher) {
        hash_agents(h, &Some(self.vertices.clone()));
        hash_f64s(h, &self.target_z_m);
        hash_f64s(h, &[self.stiffness_kn_per_m, self.weight]);
    }
    fn summary(&self) -> Json {
        json!({ "type": BEHAVIOUR, "behaviour": "edge_lift", "vertices": self.vertices.len(),
                "stiffness_kn_m": self.stiffness_kn_per_m, "weight": self.weight,
                "highest_target_m": self.target_z_m.iter().cloned().fold(f64::NEG_INFINITY, f64::max) })
    }
    fn to_json(&self) -> Json {
        let mut out = self.summary();
        out["vertex_targets"] = json!(self
            .vertices
            .iter()
            .zip(&self.target_z_m)
            .collect::<Vec<_>>());
        out
    }
    fn check_finite(&self) -> Result<(), String> {
        match first_non_finite(&self.target_z_m) {
            Some(i) => Err(format!("target height {i} is not finite")),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn the_weathers_skies_are_computed_once_per_discretisation() {
        // The second reader of an entry gets the first one's value without computing; another
        // subdivision or sample count is an entry of its own; a failed computation stores
        // nothing, so the next reader computes.
        let skies = WeatherSkies::default();
        let calls = Cell::new(0);
        let compute = |sub: SkySubdivision, samples: usize| {
            calls.set(calls.get() + 1);
            Ok::<_, ()>(DiffuseSkies::empty_for_tests(sub, samples))
        };
        let t = SkySubdivision::Tregenza;
        let r = SkySubdivision::Reinhart { mf: 2 };
        let a = skies.diffuse(t, 3, || compute(t, 3)).unwrap();
        let b = skies.diffuse(t, 3, || compute(t, 3)).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert_eq!(calls.get(), 1);
        let c = skies.diffuse(r, 3, || compute(r, 3)).unwrap();
        let d = skies.diffuse(t, 1, || compute(t, 1)).unwrap();
        assert_eq!(calls.get(), 3);
        assert_eq!((c.subdivision, d.perez_samples), (r, 1));
        assert!(skies.diffuse(r, 2, || Err::<DiffuseSkies, _>(())).is_err());
        let e = skies.diffuse(r, 2, || compute(r, 2)).unwrap();
        assert_eq!((e.subdivision, e.perez_samples, calls.get()), (r, 2, 4));
        // A reader of an entry inside that entry's own computation (what a rayon worker
        // waiting for the computation's jobs may run) computes it too instead of waiting for
        // itself; the first stored is kept.
        let m = SkySubdivision::Reinhart { mf: 4 };
        let outer = skies
            .diffuse(m, 3, || {
                let inner = skies.diffuse(m, 3, || compute(m, 3)).unwrap();
                assert_eq!(inner.subdivision, m);
                compute(m, 3)
            })
            .unwrap();
        let again = skies.diffuse(m, 3, || compute(m, 3)).unwrap();
        assert!(Arc::ptr_eq(&outer, &again));
        assert_eq!(calls.get(), 6);
    }
}
