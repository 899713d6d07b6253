use glossa::model::Model;
use glossa::muscle::units::*;
use glossa::sim::Simulator;
use glossa::system::build::EffectOptions;
fn main() {
    let m = Model::default_model(1).unwrap();
    println!(
        "nodes {} elems {} vol {:.1} cm3 dofs {}",
        m.n_nodes,
        m.elements.len(),
        m.tongue_volume * 1e6,
        m.points.layout.n_dofs
    );
    let mut s = Simulator::new(m, &EffectOptions::default());
    let zero = [0.0; N_UNITS];
    let st = s.equilibrate(&zero, 0.0).unwrap();
    let rest = s.posture();
    println!("rest: {:?} jaw {:.3}°", st, s.jaw_angle_deg());
    println!("rest posture {:?}", rest.0);
    let q_rest = s.q.clone();
    for u in 0..N_UNITS {
        s.q = q_rest.clone();
        let mut a = zero;
        a[u] = 0.2;
        match s.equilibrate(&a, 0.0) {
            Ok(st) => {
                let p = s.posture();
                let tip = [p.0[0][0] - rest.0[0][0], p.0[0][1] - rest.0[0][1]];
                let mid = [p.0[4][0] - rest.0[4][0], p.0[4][1] - rest.0[4][1]];
                let back = [p.0[7][0] - rest.0[7][0], p.0[7][1] - rest.0[7][1]];
                let d: Vec<String> = (0..12)
                    .map(|i| {
                        format!(
                            "({:+.2},{:+.2})",
                            p.0[i][0] - rest.0[i][0],
                            p.0[i][1] - rest.0[i][1]
                        )
                    })
                    .collect();
                println!("   {}", d.join(" "));
                println!("{:4} it {:2} {:6.2}ms D {:.3} tip ({:+.2},{:+.2}) mid ({:+.2},{:+.2}) back ({:+.2},{:+.2}) jaw {:+.2}°", UNIT_NAMES[u], st.iterations, st.wall_ms, p.distance(&rest), tip[0],tip[1],mid[0],mid[1],back[0],back[1], s.jaw_angle_deg());
            }
            Err(e) => println!("{} failed: {e}", UNIT_NAMES[u]),
        }
    }
}
