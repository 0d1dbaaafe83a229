//! Pass B's stripes and how they balance: `--example stripes -- dp length [kernel ratio]`.
//! Prints, for the stripes of `forces::stripes` (by the work estimate) and
//! for stripes of n/S particles each, the work of each stripe counted
//! exactly (blocks of `LANES` candidates of the forward halves, plus 2 per
//! particle that is not skipped), and the share of the larger of the two
//! halves rayon first cuts them into, against ½.
use sph::forces::{self, LANES};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let mut sets = vec![
        format!("sph.particle_spacing={}", a[0]),
        format!("sph.length={}", a[1]),
        "sph.init=rest".to_string(),
    ];
    if a.len() > 3 {
        sets.push(format!("sph.kernel={}", a[2]));
        sets.push(format!("sph.smoothing_ratio={}", a[3]));
    }
    let refs: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
    let case = physics::Case::paper().with_overrides(&refs).unwrap();
    let mut s = sph::Solver::new(&case, &|z| 0.3 * (z + 0.008).max(0.0) / 0.058);
    s.set_threads(1);
    for _ in 0..50 {
        s.step(&mut |_| {});
    }
    s.evaluate();
    let prm = s.prm;
    let mut grid = sph::solver::grid_of(&prm, &s.lattice);
    let p = &s.parts;
    grid.build(&p.x, &p.z);
    assert!(grid.is_identity());
    let n = p.len();
    let f = &s.fields;
    let reach = f.lowest_fluid - grid.support();
    // exact work per particle
    let work: Vec<u64> = (0..n)
        .map(|i| {
            if f.fluid[i] == 0.0 && f.z[i] < reach {
                return 0;
            }
            let st = grid.stencil(p.x[i], p.z[i], Some(i));
            let mut w = 2;
            for row in st.row_lo..=st.row_hi {
                for r in 0..st.runs() {
                    let sg = st.segment(row, r);
                    if sg.end > sg.start {
                        w += (sg.end - sg.start).div_ceil(LANES) as u64;
                    }
                }
            }
            w
        })
        .collect();
    let report = |name: &str, b: &[usize]| {
        let ws: Vec<u64> = b
            .windows(2)
            .map(|r| work[r[0]..r[1]].iter().sum())
            .collect();
        let tot: u64 = ws.iter().sum();
        let h = ws.len() / 2;
        let first: u64 = ws[..h].iter().sum();
        let max = ws.iter().copied().max().unwrap();
        println!(
            "{name}: {} stripes, larger half {:.3}, largest stripe {:.3} of the total; stripe shares {:?}",
            ws.len(),
            first.max(tot - first) as f64 / tot as f64,
            max as f64 / tot as f64,
            ws.iter().map(|w| (1000 * w / tot) as f64 / 1000.0).collect::<Vec<_>>()
        );
    };
    let (mut cells, mut bounds) = (Vec::new(), Vec::new());
    forces::stripes(&grid, f, n, reach, &mut cells, &mut bounds);
    println!("n = {n}, exact work {}", work.iter().sum::<u64>());
    report("balanced", &bounds);
    let sl = n.div_ceil(8).max(128);
    let even: Vec<usize> = (0..n.div_ceil(sl)).map(|k| k * sl).chain([n]).collect();
    report("n/8 each", &even);
}
