fn main() {
    let c = c3dio::C3d::load("/work/shared/data/c3d/treadmill_events.c3d").unwrap();
    let p = &c.points;
    println!("rate {} scale {} units {:?} frames {} cols {} labels {}", p.frame_rate, p.scale_factor, p.units, p.rows(), p.cols(), p.labels.len());
    println!("{:?}", &p.labels);
    let mut neg = 0; let mut zero = 0;
    for f in 0..p.rows() { for m in 0..p.cols() { let mp = &p[(f,m)]; if mp.residual < 0.0 { neg += 1 } if mp.point == [0.0;3] { zero += 1 } } }
    println!("neg residual {neg} zero points {zero}");
    for m in 0..5 { let mp = &p[(0,m)]; println!("{} {:?} {}", p.labels[m], mp.point, mp.residual); }
    println!("{:?}", c.parameters.get("POINT", "X_SCREEN"));
}
