//! Standard worker postures: every ISO/TS 15066 body region placed from where a person
//! stands, which way they face and how tall they are.
//!
//! Heights and lengths are the segment proportions of Drillis and Contini (1966) as
//! tabulated by Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed. (2009),
//! Fig. 4.1, as fractions of the stature `H`: chin 0.870 H, shoulder 0.818 H, chest (nipple
//! line) 0.720 H, elbow 0.630 H, hip 0.530 H, knee 0.285 H; shoulder width 0.259 H, hip
//! width 0.191 H; upper arm 0.186 H, forearm 0.146 H, hand 0.108 H. The radii and depths of
//! the shapes (head radius 0.0575 H, neck 0.03 H, arm 0.026 H and 0.02 H, trunk depth
//! 0.12 H, thigh 0.04 H) are this project's round figures for an adult of `H = 1.75 m`
//! (head 0.10 m, neck 0.05 m, upper arm 0.045 m, forearm 0.035 m): the shapes are
//! envelopes for contact, not a mannequin, and a cell with other figures lists its regions
//! in `[[person.regions]]`.
//!
//! **Standing at a table** (`standing-at-table`): upright, facing `facing_deg`, the table in
//! front, both forearms reaching forward from the elbows to the hands, which rest flat on the
//! table top (`table_height_m`): the hands are constrained (the table backs them), every
//! other region is free. The head has a face region in front of the skull (ISO/TS 15066
//! Table A.2 gives the face its own, lower limits); both are listed, so a contact at the
//! front of the head is checked against both. Regions: `skull`, `face`, `neck`, `chest`,
//! `abdomen`, `pelvis`, `left-upper-arm`, `right-upper-arm`, `left-forearm`,
//! `right-forearm`, `left-hand`, `right-hand`, `left-thigh`, `right-thigh`.

use hpea_iso15066::BodyRegion;

use crate::error::CellError;
use crate::params::{PostureKind, PostureParams, RegionParams, RegionShapeKind};

/// The regions of a posture, in the order of the module docs.
pub fn regions(p: &PostureParams) -> Result<Vec<RegionParams>, CellError> {
    let h = hpea_fmt::within("person.posture.height_m", p.height_m, 1.0, 2.5)?;
    let table = hpea_fmt::within("person.posture.table_height_m", p.table_height_m, 0.3, 1.5)?;
    let facing = hpea_fmt::within("person.posture.facing_deg", p.facing_deg, -360.0, 360.0)?;
    let floor = hpea_fmt::within("person.posture.floor_z_m", p.floor_z_m, -10.0, 10.0)?;
    for (i, &x) in p.position_m.iter().enumerate() {
        hpea_fmt::within(
            format_args!("person.posture.position_m[{i}]"),
            x,
            -100.0,
            100.0,
        )?;
    }
    match p.kind {
        PostureKind::StandingAtTable => standing_at_table(p.position_m, facing, h, table, floor),
    }
}

fn standing_at_table(
    at: [f64; 2],
    facing_deg: f64,
    h: f64,
    table_m: f64,
    floor_m: f64,
) -> Result<Vec<RegionParams>, CellError> {
    let (s, c) = facing_deg.to_radians().sin_cos();
    // Forward, left and up in the base frame; `pt(f, l, z)` is a point `f` ahead, `l` to the
    // left of the feet, `z` above the floor.
    let pt = |f: f64, l: f64, z: f64| [at[0] + f * c - l * s, at[1] + f * s + l * c, floor_m + z];
    let head_r = 0.0575 * h;
    let neck_r = 0.03 * h;
    let upper_r = 0.026 * h;
    let fore_r = 0.02 * h;
    let depth = 0.12 * h;
    let shoulder_half = 0.259 * h / 2.0;
    let hip_half = 0.191 * h / 2.0;
    let (chin, shoulder, chest, elbow, hip, knee) = (
        0.870 * h,
        0.818 * h,
        0.720 * h,
        0.630 * h,
        0.530 * h,
        0.285 * h,
    );
    let forearm = 0.146 * h;
    let hand = 0.108 * h;
    // The elbow slightly ahead of the shoulder; the forearm reaches down and forward to the
    // wrist resting on the table (the forearm's axis one radius above the top).
    let elbow_fwd = 0.05 * h;
    let wrist_z = table_m + fore_r;
    let drop = elbow - wrist_z;
    if !(drop >= 0.0 && drop < forearm) {
        return Err(CellError::invalid(
            "person.posture.table_height_m",
            table_m,
            &format!(
                "a table top the hands reach while standing: between {:.3} and {:.3} m for a height of {h} m",
                elbow - forearm - fore_r,
                elbow - fore_r
            ),
        ));
    }
    let wrist_fwd = elbow_fwd + (forearm * forearm - drop * drop).sqrt();
    let hand_half = [hand / 2.0, 0.045, 0.015];
    let hand_center_fwd = wrist_fwd + hand / 2.0;
    let yaw = facing_deg;
    let sphere = |name: &str, region, center: [f64; 3], r: f64| RegionParams {
        name: name.into(),
        region,
        constrained: false,
        shape: RegionShapeKind::Sphere,
        center_m: Some(center),
        radius_m: Some(r),
        a_m: None,
        b_m: None,
        half_extents_m: None,
        yaw_deg: None,
    };
    let capsule = |name: &str, region, a: [f64; 3], b: [f64; 3], r: f64| RegionParams {
        name: name.into(),
        region,
        constrained: false,
        shape: RegionShapeKind::Capsule,
        center_m: None,
        radius_m: Some(r),
        a_m: Some(a),
        b_m: Some(b),
        half_extents_m: None,
        yaw_deg: None,
    };
    let cuboid = |name: &str, region, center: [f64; 3], half: [f64; 3], constrained| RegionParams {
        name: name.into(),
        region,
        constrained,
        shape: RegionShapeKind::Box,
        center_m: Some(center),
        radius_m: None,
        a_m: None,
        b_m: None,
        half_extents_m: Some(half),
        yaw_deg: Some(yaw),
    };
    let head_z = chin + head_r;
    let trunk = |z0: f64, z1: f64, half_width: f64| {
        (
            [0.0, 0.0, 0.5 * (z0 + z1)],
            [depth / 2.0, half_width, 0.5 * (z1 - z0)],
        )
    };
    let (chest_c, chest_h) = trunk(chest - 0.06 * h, shoulder, shoulder_half - upper_r);
    let (abd_c, abd_h) = trunk(hip + 0.04 * h, chest - 0.06 * h, hip_half + 0.02 * h);
    let (pel_c, pel_h) = trunk(hip - 0.06 * h, hip + 0.04 * h, hip_half + 0.02 * h);
    let at_z = |p: [f64; 3]| pt(p[0], p[1], p[2]);
    let mut out = vec![
        sphere(
            "skull",
            BodyRegion::SkullAndForehead,
            pt(0.0, 0.0, head_z),
            head_r,
        ),
        sphere(
            "face",
            BodyRegion::Face,
            pt(0.5 * head_r, 0.0, head_z - 0.3 * head_r),
            0.6 * head_r,
        ),
        capsule(
            "neck",
            BodyRegion::Neck,
            pt(0.0, 0.0, shoulder),
            pt(0.0, 0.0, chin),
            neck_r,
        ),
        cuboid("chest", BodyRegion::Chest, at_z(chest_c), chest_h, false),
        cuboid("abdomen", BodyRegion::Abdomen, at_z(abd_c), abd_h, false),
        cuboid("pelvis", BodyRegion::Pelvis, at_z(pel_c), pel_h, false),
    ];
    for (side, l) in [("left", 1.0), ("right", -1.0)] {
        let sh = pt(0.0, l * shoulder_half, shoulder - upper_r);
        let el = pt(elbow_fwd, l * shoulder_half, elbow);
        let wr = pt(wrist_fwd, l * shoulder_half, wrist_z);
        out.push(capsule(
            &format!("{side}-upper-arm"),
            BodyRegion::UpperArmAndElbow,
            sh,
            el,
            upper_r,
        ));
        out.push(capsule(
            &format!("{side}-forearm"),
            BodyRegion::LowerArmAndWrist,
            el,
            wr,
            fore_r,
        ));
        out.push(cuboid(
            &format!("{side}-hand"),
            BodyRegion::HandAndFingers,
            pt(hand_center_fwd, l * shoulder_half, table_m + hand_half[2]),
            hand_half,
            true,
        ));
    }
    for (side, l) in [("left", 1.0), ("right", -1.0)] {
        out.push(capsule(
            &format!("{side}-thigh"),
            BodyRegion::ThighAndKnee,
            pt(0.0, l * hip_half * 0.6, hip - 0.06 * h),
            pt(0.0, l * hip_half * 0.6, knee),
            0.04 * h,
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_table() -> PostureParams {
        PostureParams {
            kind: PostureKind::StandingAtTable,
            position_m: [1.0, 0.0],
            facing_deg: 180.0,
            height_m: 1.75,
            table_height_m: 0.9,
            floor_z_m: 0.0,
        }
    }

    /// The regions sit where Winter's proportions put them: the head's top at the stature,
    /// the hands on the table top, in front of the person (towards -x when facing 180 deg).
    #[test]
    fn standing_at_table_places_the_regions() {
        let r = regions(&at_table()).unwrap();
        assert_eq!(r.len(), 14);
        let skull = &r[0];
        let top = skull.center_m.unwrap()[2] + skull.radius_m.unwrap();
        assert!((top - 1.75 * 0.870 - 2.0 * 0.0575 * 1.75).abs() < 1e-12);
        assert!((skull.center_m.unwrap()[0] - 1.0).abs() < 1e-12);
        let hand = r.iter().find(|x| x.name == "left-hand").unwrap();
        let c = hand.center_m.unwrap();
        let half = hand.half_extents_m.unwrap();
        assert!(
            (c[2] - half[2] - 0.9).abs() < 1e-12,
            "the hand rests on the table"
        );
        assert!(c[0] < 1.0 - 0.3, "in front of the person: {c:?}");
        assert!(c[1] < 0.0, "facing -x, the left hand is at -y: {c:?}");
        assert!(hand.constrained);
        assert!(r.iter().filter(|x| x.constrained).count() == 2);
    }

    #[test]
    fn a_table_out_of_reach_is_refused() {
        let mut p = at_table();
        p.table_height_m = 0.4;
        let e = regions(&p).unwrap_err().to_string();
        assert!(e.contains("person.posture.table_height_m"), "{e}");
        p.table_height_m = 0.9;
        p.height_m = f64::NAN;
        assert!(regions(&p).unwrap_err().to_string().contains("height_m"));
    }
}
