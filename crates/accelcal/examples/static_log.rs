fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rate: f64 = args[1].parse().unwrap();
    let n: usize = args[2].parse().unwrap();
    print!("{}", accelcal::noise::simulate::static_log_text(rate, n, 1));
}
