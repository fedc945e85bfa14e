//! The Annex A body-region table, embedded from `data/annex-a.toml` and
//! converted to SI units on first use.

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use crate::{BodyRegion, ContactType, IsoError};

/// The embedded data file, in the units of the standard's tables.
const ANNEX_A_TOML: &str = include_str!("../data/annex-a.toml");

/// 1 N/cm^2 = 1e4 Pa.
const PA_PER_N_PER_CM2: f64 = 1.0e4;
/// 1 N/mm = 1e3 N/m.
const N_PER_M_PER_N_PER_MM: f64 = 1.0e3;

/// One body spot of Table A.2 with its quasi-static pressure limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Spot {
    /// Kebab-case spot name, for example `forefinger-pad`.
    pub name: String,
    /// Maximum permissible quasi-static pressure in Pa (for the hand: the
    /// dominant-hand value).
    pub max_quasi_static_pressure_pa: f64,
    /// Non-dominant-hand maximum quasi-static pressure in Pa, where Table
    /// A.2 gives one (the value in parentheses); `None` elsewhere.
    pub non_dominant_max_quasi_static_pressure_pa: Option<f64>,
}

impl Spot {
    /// The lower of the dominant and non-dominant values in Pa: the limit to
    /// use when it is not known which hand is struck.
    pub fn conservative_max_quasi_static_pressure_pa(&self) -> f64 {
        self.non_dominant_max_quasi_static_pressure_pa
            .map_or(self.max_quasi_static_pressure_pa, |nd| {
                nd.min(self.max_quasi_static_pressure_pa)
            })
    }
}

/// One row of Tables A.2 and A.3, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct RegionData {
    /// The body region of this row.
    pub body_region: BodyRegion,
    /// Maximum permissible quasi-static force in N (Table A.2).
    pub max_quasi_static_force_n: f64,
    /// Effective spring constant K of the body region in N/m (Table A.3).
    pub spring_constant_n_per_m: f64,
    /// Effective mass m_H of the body region in kg (Table A.3).
    pub effective_mass_kg: f64,
    /// Whether the standard gives transient limits for this region (`false`
    /// for skull-and-forehead and face: transient head contact is not
    /// permissible).
    pub transient_permissible: bool,
    /// The region's spots with their pressure limits, in table order.
    pub spots: Vec<Spot>,
}

impl RegionData {
    /// The spot named `name` (exact kebab-case match).
    ///
    /// # Errors
    /// [`IsoError::UnknownSpot`], listing the region's spot names.
    pub fn spot(&self, name: &str) -> Result<&Spot, IsoError> {
        self.spots
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| IsoError::UnknownSpot {
                region: self.body_region.to_string(),
                name: name.to_owned(),
                allowed: self
                    .spots
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The spot with the lowest conservative pressure limit (the first one in
    /// table order on a tie).
    pub(crate) fn governing_spot(&self) -> &Spot {
        self.spots
            .iter()
            .min_by(|a, b| {
                a.conservative_max_quasi_static_pressure_pa()
                    .total_cmp(&b.conservative_max_quasi_static_pressure_pa())
            })
            .expect("every region has at least one spot (checked on load)")
    }

    /// Factor applied to the quasi-static limits for `contact`, or `None`
    /// if that contact is not permissible for this region.
    pub(crate) fn contact_factor(&self, contact: ContactType) -> Option<f64> {
        match contact {
            ContactType::QuasiStatic => Some(1.0),
            ContactType::Transient => self
                .transient_permissible
                .then(|| provenance().transient_factor),
        }
    }
}

/// Where the table comes from and the transient rule it applies.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct Provenance {
    /// The standard and tables the values are taken from.
    pub source: String,
    /// How the values were gathered (public secondary sources) and the
    /// instruction to cross-check them before a release.
    pub gathered_from: String,
    /// The transient-contact rule in words.
    pub transient_rule: String,
    /// Transient limits are this factor times the quasi-static limits (2).
    pub transient_factor: f64,
}

/// The parsed, SI-converted table.
#[derive(Debug)]
struct Table {
    provenance: Provenance,
    /// Indexed by [`BodyRegion::index`].
    regions: Vec<RegionData>,
}

fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| {
        parse_table(ANNEX_A_TOML)
            .unwrap_or_else(|e| panic!("embedded data/annex-a.toml is invalid: {e}"))
    })
}

/// The Table A.2/A.3 row for `region`, in SI units.
pub fn region_data(region: BodyRegion) -> &'static RegionData {
    &table().regions[region.index()]
}

/// Source and transient rule of the embedded table.
pub fn provenance() -> &'static Provenance {
    &table().provenance
}

/// Maximum permissible force in N for `region` and `contact`.
///
/// Quasi-static: the Table A.2 value. Transient: twice that value. `None`
/// for transient contact with skull-and-forehead or face, which is not
/// permissible.
pub fn force_limit_n(region: BodyRegion, contact: ContactType) -> Option<f64> {
    let data = region_data(region);
    data.contact_factor(contact)
        .map(|f| f * data.max_quasi_static_force_n)
}

/// Maximum permissible pressure in Pa for `region` and `contact`, using the
/// region's lowest (most conservative) spot value, non-dominant-hand values
/// included.
///
/// Transient limits are twice the quasi-static ones; `None` for transient
/// contact with skull-and-forehead or face, which is not permissible.
pub fn pressure_limit_pa(region: BodyRegion, contact: ContactType) -> Option<f64> {
    let data = region_data(region);
    let spot = data.governing_spot();
    data.contact_factor(contact)
        .map(|f| f * spot.conservative_max_quasi_static_pressure_pa())
}

/// Maximum permissible pressure in Pa at the named spot of `region`.
///
/// For hand spots with a non-dominant-hand value the lower value is used.
/// Transient limits are twice the quasi-static ones; `Ok(None)` for transient
/// contact with skull-and-forehead or face, which is not permissible.
///
/// # Errors
/// [`IsoError::UnknownSpot`] if `spot_name` is not a spot of `region`.
pub fn pressure_limit_for_spot_pa(
    region: BodyRegion,
    spot_name: &str,
    contact: ContactType,
) -> Result<Option<f64>, IsoError> {
    let data = region_data(region);
    let spot = data.spot(spot_name)?;
    Ok(data
        .contact_factor(contact)
        .map(|f| f * spot.conservative_max_quasi_static_pressure_pa()))
}

// ---------------------------------------------------------------------------
// Raw file format (the table's own units, unit in every key name).

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    provenance: RawProvenance,
    region: Vec<RawRegion>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProvenance {
    source: String,
    gathered_from: String,
    transient_rule: String,
    transient_factor: f64,
    units: RawUnits,
}

/// The unit declared for every numeric key; checked against the conversion
/// factors this module applies.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUnits {
    max_quasi_static_force_n: String,
    max_pressure_n_per_cm2: String,
    non_dominant_max_pressure_n_per_cm2: String,
    spring_constant_n_per_mm: String,
    effective_mass_kg: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegion {
    name: BodyRegion,
    max_quasi_static_force_n: f64,
    spring_constant_n_per_mm: f64,
    effective_mass_kg: f64,
    transient_permissible: bool,
    spots: Vec<RawSpot>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpot {
    name: String,
    max_pressure_n_per_cm2: f64,
    #[serde(default)]
    non_dominant_max_pressure_n_per_cm2: Option<f64>,
}

fn check_unit(key: &str, declared: &str, expected: &str) -> Result<(), String> {
    // The unit is the first word; anything after it is commentary.
    match declared.split_whitespace().next() {
        Some(unit) if unit == expected => Ok(()),
        _ => Err(format!(
            "provenance.units.{key} is `{declared}`, expected `{expected}`"
        )),
    }
}

fn check_positive(what: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(format!("{what} = {value} must be finite and > 0"))
    }
}

fn is_kebab_case(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('-')
        && !name.ends_with('-')
        && !name.contains("--")
        && name
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-')
}

/// Parses and validates the data file and converts it to SI units.
fn parse_table(src: &str) -> Result<Table, String> {
    let raw: RawFile = toml::from_str(src).map_err(|e| e.to_string())?;

    let units = &raw.provenance.units;
    check_unit(
        "max_quasi_static_force_n",
        &units.max_quasi_static_force_n,
        "N",
    )?;
    check_unit(
        "max_pressure_n_per_cm2",
        &units.max_pressure_n_per_cm2,
        "N/cm^2",
    )?;
    check_unit(
        "non_dominant_max_pressure_n_per_cm2",
        &units.non_dominant_max_pressure_n_per_cm2,
        "N/cm^2",
    )?;
    check_unit(
        "spring_constant_n_per_mm",
        &units.spring_constant_n_per_mm,
        "N/mm",
    )?;
    check_unit("effective_mass_kg", &units.effective_mass_kg, "kg")?;
    let transient_factor = check_positive(
        "provenance.transient_factor",
        raw.provenance.transient_factor,
    )?;

    let mut slots: Vec<Option<RegionData>> = vec![None; BodyRegion::ALL.len()];
    for r in raw.region {
        let name = r.name;
        let mut spots: Vec<Spot> = Vec::with_capacity(r.spots.len());
        for s in r.spots {
            if !is_kebab_case(&s.name) {
                return Err(format!("{name}: spot name `{}` is not kebab-case", s.name));
            }
            if spots.iter().any(|o| o.name == s.name) {
                return Err(format!("{name}: duplicate spot `{}`", s.name));
            }
            let what = format!("{name}.{}.max_pressure_n_per_cm2", s.name);
            let p = check_positive(&what, s.max_pressure_n_per_cm2)?;
            let nd = s
                .non_dominant_max_pressure_n_per_cm2
                .map(|v| {
                    let what = format!("{name}.{}.non_dominant_max_pressure_n_per_cm2", s.name);
                    check_positive(&what, v)
                })
                .transpose()?;
            spots.push(Spot {
                name: s.name,
                max_quasi_static_pressure_pa: p * PA_PER_N_PER_CM2,
                non_dominant_max_quasi_static_pressure_pa: nd.map(|v| v * PA_PER_N_PER_CM2),
            });
        }
        if spots.is_empty() {
            return Err(format!("{name}: no spots"));
        }
        let data = RegionData {
            body_region: name,
            max_quasi_static_force_n: check_positive(
                &format!("{name}.max_quasi_static_force_n"),
                r.max_quasi_static_force_n,
            )?,
            spring_constant_n_per_m: check_positive(
                &format!("{name}.spring_constant_n_per_mm"),
                r.spring_constant_n_per_mm,
            )? * N_PER_M_PER_N_PER_MM,
            effective_mass_kg: check_positive(
                &format!("{name}.effective_mass_kg"),
                r.effective_mass_kg,
            )?,
            transient_permissible: r.transient_permissible,
            spots,
        };
        let slot = &mut slots[name.index()];
        if slot.is_some() {
            return Err(format!("duplicate region `{name}`"));
        }
        *slot = Some(data);
    }

    let regions = slots
        .into_iter()
        .zip(BodyRegion::ALL)
        .map(|(slot, region)| slot.ok_or_else(|| format!("missing region `{region}`")))
        .collect::<Result<Vec<_>, _>>()?;

    Ok(Table {
        provenance: Provenance {
            source: raw.provenance.source,
            gathered_from: raw.provenance.gathered_from,
            transient_rule: raw.provenance.transient_rule,
            transient_factor,
        },
        regions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spot values typed from the reference notes, in N/cm^2:
    /// (name, dominant, non-dominant).
    type SpotRow = (&'static str, f64, Option<f64>);

    /// One row typed from the reference notes, in the table's own units:
    /// (region, spots, force N, K N/mm, m_H kg).
    type Row = (BodyRegion, &'static [SpotRow], f64, f64, f64);

    const EXPECTED: [Row; 12] = [
        (
            BodyRegion::SkullAndForehead,
            &[("forehead", 130.0, None), ("temple", 110.0, None)],
            130.0,
            150.0,
            4.4,
        ),
        (
            BodyRegion::Face,
            &[("masticatory-muscle", 110.0, None)],
            65.0,
            75.0,
            4.4,
        ),
        (
            BodyRegion::Neck,
            &[
                ("neck-muscle", 140.0, None),
                ("seventh-neck-muscle", 210.0, None),
            ],
            150.0,
            50.0,
            1.2,
        ),
        (
            BodyRegion::BackAndShoulders,
            &[
                ("shoulder-joint", 160.0, None),
                ("fifth-lumbar-vertebra", 210.0, None),
            ],
            210.0,
            35.0,
            40.0,
        ),
        (
            BodyRegion::Chest,
            &[("sternum", 120.0, None), ("pectoral-muscle", 170.0, None)],
            140.0,
            25.0,
            40.0,
        ),
        (
            BodyRegion::Abdomen,
            &[("abdominal-muscle", 140.0, None)],
            110.0,
            10.0,
            40.0,
        ),
        (
            BodyRegion::Pelvis,
            &[("pelvic-bone", 210.0, None)],
            180.0,
            25.0,
            40.0,
        ),
        (
            BodyRegion::UpperArmAndElbow,
            &[("deltoid", 190.0, None), ("humerus", 220.0, None)],
            150.0,
            30.0,
            3.0,
        ),
        (
            BodyRegion::LowerArmAndWrist,
            &[
                ("radial-bone", 190.0, None),
                ("forearm-muscle", 180.0, None),
                ("arm-nerve", 180.0, None),
            ],
            160.0,
            40.0,
            2.0,
        ),
        (
            BodyRegion::HandAndFingers,
            &[
                ("forefinger-pad", 300.0, Some(270.0)),
                ("forefinger-end-joint", 280.0, Some(220.0)),
                ("thenar-eminence", 200.0, None),
                ("palm", 260.0, None),
                ("back-of-hand", 200.0, Some(190.0)),
            ],
            140.0,
            75.0,
            0.6,
        ),
        (
            BodyRegion::ThighAndKnee,
            &[("thigh-muscle", 250.0, None), ("kneecap", 220.0, None)],
            220.0,
            50.0,
            75.0,
        ),
        (
            BodyRegion::LowerLeg,
            &[("shin", 220.0, None), ("calf-muscle", 210.0, None)],
            130.0,
            60.0,
            75.0,
        ),
    ];

    #[test]
    fn parsed_table_matches_reference_notes() {
        for (region, spots, force, k_n_per_mm, mass) in EXPECTED {
            let d = region_data(region);
            assert_eq!(d.body_region, region);
            assert_eq!(d.max_quasi_static_force_n, force, "{region}");
            assert_eq!(d.spring_constant_n_per_m, k_n_per_mm * 1e3, "{region}");
            assert_eq!(d.effective_mass_kg, mass, "{region}");
            let head = matches!(region, BodyRegion::SkullAndForehead | BodyRegion::Face);
            assert_eq!(d.transient_permissible, !head, "{region}");
            assert_eq!(d.spots.len(), spots.len(), "{region}");
            for (spot, (name, p, nd)) in d.spots.iter().zip(spots) {
                assert_eq!(spot.name, *name, "{region}");
                assert_eq!(
                    spot.max_quasi_static_pressure_pa,
                    p * 1e4,
                    "{region} {name}"
                );
                assert_eq!(
                    spot.non_dominant_max_quasi_static_pressure_pa,
                    nd.map(|v| v * 1e4),
                    "{region} {name}"
                );
            }
        }
    }

    #[test]
    fn provenance_names_the_source_and_transient_rule() {
        let p = provenance();
        assert!(p.source.contains("ISO/TS 15066:2016"));
        assert!(p.source.contains("Table A.2") && p.source.contains("Table A.3"));
        assert!(p.gathered_from.contains("secondary sources"));
        assert!(p.gathered_from.contains("Cross-check"));
        assert!(p.transient_rule.contains("twice"));
        assert_eq!(p.transient_factor, 2.0);
    }

    #[test]
    fn force_limits() {
        use ContactType::*;
        assert_eq!(force_limit_n(BodyRegion::Chest, QuasiStatic), Some(140.0));
        assert_eq!(force_limit_n(BodyRegion::Chest, Transient), Some(280.0));
        assert_eq!(
            force_limit_n(BodyRegion::SkullAndForehead, QuasiStatic),
            Some(130.0)
        );
        assert_eq!(force_limit_n(BodyRegion::SkullAndForehead, Transient), None);
        assert_eq!(force_limit_n(BodyRegion::Face, QuasiStatic), Some(65.0));
        assert_eq!(force_limit_n(BodyRegion::Face, Transient), None);
        for region in BodyRegion::ALL {
            let qs = force_limit_n(region, QuasiStatic).unwrap();
            if let Some(t) = force_limit_n(region, Transient) {
                assert_eq!(t, 2.0 * qs, "{region}");
            }
        }
    }

    #[test]
    fn pressure_limits_use_the_most_conservative_spot() {
        use ContactType::*;
        let cases = [
            (BodyRegion::SkullAndForehead, 110.0),
            (BodyRegion::Chest, 120.0),
            (BodyRegion::LowerArmAndWrist, 180.0),
            (BodyRegion::HandAndFingers, 190.0), // back of hand, non-dominant
            (BodyRegion::LowerLeg, 210.0),
        ];
        for (region, n_per_cm2) in cases {
            assert_eq!(
                pressure_limit_pa(region, QuasiStatic),
                Some(n_per_cm2 * 1e4)
            );
        }
        assert_eq!(
            pressure_limit_pa(BodyRegion::Chest, Transient),
            Some(240.0e4)
        );
        assert_eq!(
            pressure_limit_pa(BodyRegion::SkullAndForehead, Transient),
            None
        );
        assert_eq!(pressure_limit_pa(BodyRegion::Face, Transient), None);
        assert_eq!(
            region_data(BodyRegion::LowerArmAndWrist)
                .governing_spot()
                .name,
            "forearm-muscle"
        );
    }

    #[test]
    fn spot_pressure_limits() {
        use ContactType::*;
        let hand = BodyRegion::HandAndFingers;
        assert_eq!(
            pressure_limit_for_spot_pa(hand, "forefinger-pad", QuasiStatic),
            Ok(Some(270.0e4))
        );
        assert_eq!(
            pressure_limit_for_spot_pa(hand, "palm", Transient),
            Ok(Some(520.0e4))
        );
        assert_eq!(
            pressure_limit_for_spot_pa(BodyRegion::SkullAndForehead, "forehead", QuasiStatic),
            Ok(Some(130.0e4))
        );
        assert_eq!(
            pressure_limit_for_spot_pa(BodyRegion::SkullAndForehead, "forehead", Transient),
            Ok(None)
        );
        let err = pressure_limit_for_spot_pa(hand, "thumb", QuasiStatic).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("`thumb`") && msg.contains("hand-and-fingers"),
            "{msg}"
        );
        assert!(
            msg.contains("forefinger-pad, forefinger-end-joint"),
            "{msg}"
        );
        let spot = region_data(hand).spot("back-of-hand").unwrap();
        assert_eq!(spot.max_quasi_static_pressure_pa, 200.0e4);
        assert_eq!(spot.conservative_max_quasi_static_pressure_pa(), 190.0e4);
    }

    #[test]
    fn loader_rejects_bad_files() {
        let good = ANNEX_A_TOML;
        assert!(parse_table(good).is_ok());
        let cases = [
            (
                good.replacen(
                    "effective_mass_kg = 4.4",
                    "effective_mass_kg = 4.4\nmass = 1.0",
                    1,
                ),
                "unknown field",
            ),
            (
                good.replacen(
                    "{ name = \"forehead\",",
                    "{ name = \"forehead\", area_cm2 = 1.0,",
                    1,
                ),
                "unknown field",
            ),
            (
                good.replacen("transient_factor = 2.0", "transient_factor = 2.0\nx = 1", 1),
                "unknown field",
            ),
            (
                good.replacen("name = \"face\"", "name = \"Face\"", 1),
                "unknown variant",
            ),
            (
                good.replacen("name = \"face\"", "name = \"neck\"", 1),
                "duplicate region `neck`",
            ),
            (
                good.replacen("effective_mass_kg = 4.4", "effective_mass_kg = -4.4", 1),
                "skull-and-forehead.effective_mass_kg",
            ),
            (
                good.replacen(
                    "spring_constant_n_per_mm = \"N/mm\"",
                    "spring_constant_n_per_mm = \"N/m\"",
                    1,
                ),
                "expected `N/mm`",
            ),
            (
                good.replacen("{ name = \"temple\"", "{ name = \"Temple\"", 1),
                "not kebab-case",
            ),
            (
                good.replacen("{ name = \"temple\"", "{ name = \"forehead\"", 1),
                "duplicate spot",
            ),
        ];
        for (src, needle) in cases {
            assert_ne!(src, good, "replacement for `{needle}` did not apply");
            let err = parse_table(&src).unwrap_err();
            assert!(err.contains(needle), "`{err}` lacks `{needle}`");
        }
        let lower_leg = good.find("[[region]]\nname = \"lower-leg\"").unwrap();
        let err = parse_table(&good[..lower_leg]).unwrap_err();
        assert!(err.contains("missing region `lower-leg`"), "{err}");
    }
}
