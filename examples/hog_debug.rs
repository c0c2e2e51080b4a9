//! Dev tool: where the HOG descriptor of a reference patch differs from OpenCV's.
use ballboy::vision::hog::descriptor;
fn main() {
    let name = std::env::args().nth(1).unwrap_or("person_dev000".into());
    let dir = std::path::Path::new("../shared/fixtures/hog");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("hog_reference.json")).unwrap())
            .unwrap();
    let want: Vec<f64> = v["patches"][&name]["descriptor"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let img = image::open(dir.join("patches").join(format!("{name}.png"))).unwrap();
    println!("{:?}", img.color());
    let got = descriptor(&img.to_rgb8());
    let mut n = 0;
    for (i, (a, b)) in got.iter().zip(&want).enumerate() {
        if (f64::from(*a) - b).abs() > 1e-4 {
            n += 1;
            if n < 40 {
                let blk = i / 36;
                println!(
                    "{i}: block ({}, {}) cell {} bin {}: {a:.5} vs {b:.5}",
                    blk / 15,
                    blk % 15,
                    (i % 36) / 9,
                    i % 9
                );
            }
        }
    }
    println!("{n} differ");
}
