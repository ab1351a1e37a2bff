//! The run report page rendered for real: a short local run, `tennis-evaluator report`, then
//! headless Chromium (Debian's package, which `launch/test.sh` installs where it can; without it
//! the test says so and passes nothing off as checked) lays the page out. Every figure must be
//! drawn: its SVG has a box of some size with shapes in it, and its region of the screenshot is
//! not blank. The page must be self-contained.

use std::path::{Path, PathBuf};
use std::process::Command;
use tennis_e2e::{binary, scratch};

/// Chromium's binary on the PATH, if any.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// Appended to a copy of the page: measures every figure once the page is laid out and writes
/// the measurements into the DOM, which `--dump-dom` prints.
const MEASURE: &str = r#"<script>
const figures = [...document.querySelectorAll('figure.plot')].map(f => {
  const svg = f.querySelector('svg');
  const r = f.getBoundingClientRect();
  const box = svg ? svg.getBBox() : {width: 0, height: 0};
  return {id: f.id, x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height,
          box_w: box.width, box_h: box.height,
          shapes: svg ? svg.querySelectorAll('path,polyline,polygon,rect,circle,line,text').length : 0};
});
const pre = document.createElement('pre');
pre.id = 'measured';
pre.textContent = JSON.stringify({height: document.documentElement.scrollHeight, figures});
document.body.appendChild(pre);
</script>"#;

const WIDTH: u32 = 1400;

fn headless(chromium: &Path, args: &[String]) -> std::process::Output {
    let output = Command::new(chromium)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"])
        .args(["--force-device-scale-factor=1", "--no-first-run", "--disable-extensions"])
        .args(args)
        .output()
        .expect("running chromium");
    assert!(output.status.success(), "chromium: {}", String::from_utf8_lossy(&output.stderr));
    output
}

#[test]
fn the_report_page_draws_every_figure_in_headless_chromium() {
    let dir = scratch("report-page");
    let runs = dir.join("runs");
    let learner = Command::new(binary("tennis-learner"))
        .args(["local", "--matches", "3", "--seed", "1", "--run-id", "page", "--runs-dir"])
        .arg(&runs)
        .output()
        .unwrap();
    assert!(learner.status.success(), "{}", String::from_utf8_lossy(&learner.stderr));
    let run = runs.join("page");
    let report = Command::new(binary("tennis-evaluator"))
        .args(["report", "--matches", "40"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(report.status.success(), "{}", String::from_utf8_lossy(&report.stderr));
    let page = run.join("report.html");
    assert_eq!(String::from_utf8_lossy(&report.stdout).trim(), page.display().to_string());
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: nothing is fetched; the only URL is the SVG namespace.
    for tag in ["<img", "<link", "<script", "<iframe", "url("] {
        assert!(!html.contains(tag), "the page holds {tag}");
    }
    assert_eq!(
        html.matches("http").count(),
        html.matches("http://www.w3.org/2000/svg").count(),
        "the page refers to something outside it"
    );
    let expected = html.matches("<figure class=\"plot\"").count();
    assert!(expected >= 8, "{expected} figures on the page");

    let Some(chromium) = chromium() else {
        eprintln!(
            "SKIPPED: no chromium on the PATH (launch/test.sh installs Debian's package as root)"
        );
        return;
    };
    let measured_page = dir.join("measured.html");
    std::fs::write(&measured_page, html.replace("</body>", &format!("{MEASURE}</body>"))).unwrap();
    let url = format!("file://{}", measured_page.display());
    let dump = headless(
        &chromium,
        &[format!("--window-size={WIDTH},1000"), "--dump-dom".into(), url.clone()],
    );
    let dom = String::from_utf8_lossy(&dump.stdout);
    let start = dom.find("<pre id=\"measured\">").expect("the measurement ran") + 19;
    let end = start + dom[start..].find("</pre>").unwrap();
    let text = dom[start..end].replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&");
    let measured: serde_json::Value = serde_json::from_str(&text).unwrap();
    let figures = measured["figures"].as_array().unwrap();
    assert_eq!(figures.len(), expected);

    let height = measured["height"].as_f64().unwrap().ceil() as u32;
    let screenshot = dir.join("page.png");
    headless(
        &chromium,
        &[
            format!("--window-size={WIDTH},{height}"),
            format!("--screenshot={}", screenshot.display()),
            url,
        ],
    );
    let decoder = png::Decoder::new(std::fs::File::open(&screenshot).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut pixels).unwrap();
    let channels = frame.line_size / frame.width as usize;
    for figure in figures {
        let id = figure["id"].as_str().unwrap();
        let number = |key: &str| figure[key].as_f64().unwrap();
        assert!(number("box_w") > 100.0 && number("box_h") > 100.0, "{id}: laid out as {figure}");
        assert!(number("shapes") > 10.0, "{id}: {figure}");
        // The figure's region of the screenshot: enough ink, in several colours.
        let (x0, y0) = (number("x") as u32, number("y") as u32);
        let (x1, y1) = (
            (x0 + number("w") as u32).min(frame.width),
            (y0 + number("h") as u32).min(frame.height),
        );
        let mut ink = 0u64;
        let mut colours = std::collections::HashSet::new();
        for y in y0..y1 {
            for x in x0..x1 {
                let at = y as usize * frame.line_size + x as usize * channels;
                let rgb = [pixels[at], pixels[at + 1], pixels[at + 2]];
                if rgb.iter().any(|&c| c < 230) {
                    ink += 1;
                    colours.insert(rgb.map(|c| c / 32));
                }
            }
        }
        let area = u64::from((x1 - x0) * (y1 - y0)).max(1);
        assert!(ink * 100 > area, "{id}: {ink} inked pixels of {area}: blank");
        assert!(colours.len() >= 3, "{id}: {} colours", colours.len());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
