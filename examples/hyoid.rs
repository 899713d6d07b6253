//! How far a fully active HG (and GH, JO) moves the hyoid from rest (cm): the README's check
//! of the suspension stiffness.
use glossa::model::Model;
use glossa::muscle::units::*;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
fn main() {
    let mut s = Simulator::new(Model::default_model(1).unwrap(), &EffectOptions::default());
    s.equilibrate(&[0.0; N_UNITS], 0.0).unwrap();
    let rest = s.snapshot(0.0, &[0.0; N_UNITS]).hyoid_cm;
    for u in ["HG", "GH", "JO"] {
        let a = parse_activations(&format!("{u}=1")).unwrap();
        s.reset_to_rest();
        s.equilibrate(&a, 0.0).unwrap();
        let h = s.snapshot(0.0, &a).hyoid_cm;
        let d = ((h[0] - rest[0]).powi(2) + (h[1] - rest[1]).powi(2)).sqrt();
        println!(
            "{u}=1: hyoid moves ({:+.3}, {:+.3}) cm, |d| = {d:.3} cm",
            h[0] - rest[0],
            h[1] - rest[1]
        );
    }
}
