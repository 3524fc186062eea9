//! The PIM against the random baseline on the paper's benchmark.

use pintwin_core::PimParams;
use pintwin_pim::PimOptions;
use pintwin_pim::bench::{self, BenchConfig, TaskKind};

fn learned() -> PimParams {
    PimParams { n_smp: 334, n_gen: 2, n_pop: 44, n_elite: 15, sigma_x_m: 0.000405, sigma_y_m: 0.000363, ..PimParams::default() }
}

#[test]
fn print_all() {
    let qs: Vec<f64> = std::env::var("QS").unwrap_or("0.05".into()).split(',').map(|s| s.parse().unwrap()).collect();
    let mb: f64 = std::env::var("MB").unwrap_or("0.0003".into()).parse().unwrap();
    let bp: f64 = std::env::var("BP").unwrap_or("0.1".into()).parse().unwrap();
    let mut component = pintwin_core::ComponentSpec::paper_dip8();
    component.defect_prior = pintwin_core::DefectPrior { bent_probability: bp, max_bend_m: mb };
    for q in qs {
        let pim_options = PimOptions { gross_defect_probability: q };
    let ns: u32 = std::env::var("NS").unwrap_or("500".into()).parse().unwrap();
    let ng: u32 = std::env::var("NG").unwrap_or("10".into()).parse().unwrap();
    for (name, params) in [("default", PimParams { n_smp: ns, n_gen: ng, ..PimParams::default() }), ("learned", learned())] {
        let r = bench::run(&BenchConfig { params, pim_options, component: component.clone(), ..Default::default() }).unwrap();
        println!("q={q} {name}: pim L {:.2} succ {:.2} Lsucc {:.2} unins {:.2} t {:.2e} p99 {:.2e}| base L {:.2} succ {:.2} Lsucc {:.2}", r.pim.mean_trials, r.pim.success_rate, r.pim.mean_trials_to_success, r.pim.uninsertable_rate, r.pim.mean_compute_s, r.pim.p99_compute_s, r.baseline.mean_trials, r.baseline.success_rate, r.baseline.mean_trials_to_success);
        let r = bench::run(&BenchConfig { params, pim_options, component: component.clone(), kind: TaskKind::Uninsertable, ..Default::default() }).unwrap();
        println!("q={q} {name} uninsertable: recognised {:.2}", r.pim.uninsertable_rate);
    }
    }
}
