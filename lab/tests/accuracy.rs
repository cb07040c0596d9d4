//! Accuracy against the ray-traced reference on the boxes-on-a-floor configuration (R = the
//! box size), after the blur, over pixels away from silhouettes: the figures the HBAO/GTAO
//! work promised (gtao within 0.035 RMSE, hbao within 0.06; Intel's XeGTAO at High scores
//! 0.040 on this configuration).

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use vkao::settings::AoSettings;
use vkao::Method;
use vkao_lab::reference::{render_reference, ReferenceSettings};
use vkao_lab::report::metrics::compare;

#[test]
fn gtao_and_hbao_meet_their_error_targets_on_boxes() {
    let (width, height) = (160, 90);
    let (scene, frame) = boxes_view(width, height);
    let view = scene.default_view;
    let ao = AoSettings {
        methods: Method::ALL.to_vec(),
        radius: view.radius,
        ..AoSettings::default()
    };
    let result = render(&scene.mesh, frame, ao);
    let reference = ReferenceSettings::uncached(256, 1);
    let truth = render_reference(&scene.mesh, &frame, view.radius, &reference).unwrap();
    let rmse = |method: Method| {
        let (_, values) = result.ao.iter().find(|(m, _)| *m == method).unwrap();
        let report = compare(
            values,
            &truth.k,
            &result.linear_depth,
            width as usize,
            height as usize,
        );
        assert!(report.interior.pixels > (width * height) as usize / 4);
        report.interior.rmse.unwrap()
    };
    let (gtao, hbao) = (rmse(Method::Gtao), rmse(Method::Hbao));
    let (ssao, hemi) = (rmse(Method::Ssao), rmse(Method::Hemi));
    // Measured here: ssao 0.092, hemi 0.057, hbao 0.048, gtao 0.021 (0.024 before gtao's
    // slab was clipped to the R-sphere at 0.5 R, 0.027 before its weighted denoise).
    println!("interior RMSE: ssao {ssao:.4}, hemi {hemi:.4}, hbao {hbao:.4}, gtao {gtao:.4}");
    assert!(gtao < 0.035, "gtao RMSE {gtao}");
    assert!(hbao < 0.06, "hbao RMSE {hbao}");
    assert!(gtao < hemi && gtao < ssao);
}
