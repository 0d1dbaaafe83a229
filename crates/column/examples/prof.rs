fn main() {
    let n: usize = std::env::args().nth(1).map_or(2000, |s| s.parse().unwrap());
    let st = if n == 100 { "1.5" } else { "0" };
    let case = physics::Case::paper().with_overrides(&[&format!("column.cells={n}"), &format!("column.stretching={st}")]).unwrap();
    let reps = 4_000_000 / n;
    let t = std::time::Instant::now();
    for _ in 0..reps { std::hint::black_box(column::solve_steady(&case).unwrap()); }
    println!("{n}: {:?}", t.elapsed() / reps as u32);
}
