//! One self-contained HTML page per run (`report.html`): the settings, the error tables, the
//! GPU time of each pass, charts, and each method's image against the reference's with an
//! A/B slider and a toggle to its error map. Images are inlined as `data:` URIs and the one
//! script is inline, so the page needs no network and no other file; every string from the
//! run (scene paths, glTF names) is HTML-escaped.
//!
//! The page is written from a [`Page`], which the commands build from the same typed
//! report they write as JSON; every number cell carries its exact value in `data-value`, so
//! a test can hold the page to the JSON. Opened with `#selftest`, the page checks itself
//! (each slider moves its overlay, each toggle swaps its image, every image and chart has
//! a box, no script error) and writes the outcome into `#selftest`; with `#slider=N` every
//! slider starts at N percent, for screenshots.

use std::fmt::Write as _;

/// A page of a run.
#[derive(Debug, Clone, Default)]
pub struct Page {
    /// The title (the command and scene).
    pub title: String,
    /// One line under it (device, commit, time).
    pub subtitle: String,
    /// The run's settings, name and value.
    pub settings: Vec<(String, String)>,
    /// Tables of figures (errors, the baseline's comparison).
    pub tables: Vec<Table>,
    /// Bar charts (GPU time per pass).
    pub bars: Vec<BarChart>,
    /// Line charts (error per frame along a camera path).
    pub lines: Vec<LineChart>,
    /// Pictures drawn elsewhere (the bench's Pareto plot).
    pub pictures: Vec<Picture>,
    /// Each method's image against the reference's.
    pub comparisons: Vec<Comparison>,
}

/// A table: a caption, a header row and rows of cells.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// What it shows.
    pub caption: String,
    /// The column names.
    pub header: Vec<String>,
    /// The rows.
    pub rows: Vec<Vec<Cell>>,
    /// Shown folded (behind its caption) after the pictures, for a long table.
    pub folded: bool,
}

/// One cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Text.
    Text(String),
    /// A number shown with `decimals` decimals (a sign with `signed`), its exact value kept
    /// in `data-value`; `None` shows a dash.
    Number {
        /// The value.
        value: Option<f64>,
        /// Decimals shown.
        decimals: usize,
        /// Whether a + is shown before positive values.
        signed: bool,
    },
}

impl Cell {
    /// A number with `decimals` decimals.
    pub fn number(value: Option<f64>, decimals: usize) -> Cell {
        Cell::Number {
            value,
            decimals,
            signed: false,
        }
    }

    /// A number with a sign.
    pub fn signed(value: Option<f64>, decimals: usize) -> Cell {
        Cell::Number {
            value,
            decimals,
            signed: true,
        }
    }
}

/// Horizontal bars with their values.
#[derive(Debug, Clone, Default)]
pub struct BarChart {
    /// What it shows.
    pub title: String,
    /// The values' unit.
    pub unit: String,
    /// Each bar's label and value.
    pub bars: Vec<(String, f64)>,
}

/// Lines of points.
#[derive(Debug, Clone, Default)]
pub struct LineChart {
    /// What it shows.
    pub title: String,
    /// The x axis.
    pub x_label: String,
    /// The y axis.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// One line of a [`LineChart`].
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Its name.
    pub name: String,
    /// Its colour (sRGB).
    pub rgb: [u8; 3],
    /// Its points.
    pub points: Vec<(f64, f64)>,
}

/// A PNG drawn elsewhere.
#[derive(Debug, Clone, Default)]
pub struct Picture {
    /// What it shows.
    pub caption: String,
    /// The PNG file's bytes.
    pub png: Vec<u8>,
}

/// A method's image against the reference's: PNG files' bytes.
#[derive(Debug, Clone, Default)]
pub struct Comparison {
    /// The method's name.
    pub name: String,
    /// Its AO.
    pub method: Vec<u8>,
    /// The reference's AO.
    pub reference: Vec<u8>,
    /// Its error map, when there is one.
    pub error_map: Option<Vec<u8>>,
}

/// `text` with the characters HTML gives a meaning escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A PNG's bytes as a `data:` URI.
fn png_uri(png: &[u8]) -> String {
    format!("data:image/png;base64,{}", base64(png))
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222;max-width:80em}\
h1{font-size:1.4em;margin-bottom:0}summary{font-weight:bold;margin:1em 0}.subtitle{color:#555;margin-top:.2em}\
table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;\
padding:.2em .6em;text-align:right}th{background:#eee}td.text{text-align:left}\
caption{text-align:left;font-weight:bold;padding:.3em 0}\
.chart{display:block;margin:.5em 0 1.5em;background:#fff}\
.comparisons{display:flex;flex-wrap:wrap;gap:1.5em}.ab{display:grid;justify-items:start;align-items:start}\
.ab img{grid-area:1/1;display:block;image-rendering:pixelated}.ab img[hidden]{display:none}\
input.slider{display:block;width:100%;margin:.3em 0}.ab{border:1px solid #bbb}figure{margin:0}figcaption{font-weight:bold}";

/// The page's one script: the sliders, the toggles, and the self-test (`#selftest`). The
/// self-test is synchronous, so a headless `--dump-dom` taken after the load event sees its
/// outcome; a hidden error map has no box, so its toggle's check measures it while shown.
const SCRIPT: &str = r#"
const errors = [];
window.addEventListener('error', e => errors.push(String(e.message)));
function clip(slider) {
  const top = slider.closest('figure').querySelector('img.top');
  top.style.clipPath = 'inset(0 ' + (100 - slider.value) + '% 0 0)';
}
function toggle(button) {
  const figure = button.closest('figure');
  const map = figure.querySelector('img.map');
  const showing = map.hidden;
  map.hidden = !showing;
  for (const img of figure.querySelectorAll('img.top, img.bottom')) img.hidden = showing;
  button.textContent = showing ? 'show AO' : 'show error map';
  figure.querySelector('input.slider').disabled = showing;
}
const start = /slider=(\d+)/.exec(location.hash);
for (const s of document.querySelectorAll('input.slider')) {
  if (start) s.value = start[1];
  s.addEventListener('input', () => clip(s));
  clip(s);
}
for (const b of document.querySelectorAll('button.toggle')) {
  b.addEventListener('click', () => toggle(b));
}
function selftest() {
  const lines = [];
  let ok = errors.length === 0;
  for (const e of errors) lines.push('script error: ' + e);
  for (const s of document.querySelectorAll('input.slider')) {
    const top = s.closest('figure').querySelector('img.top');
    s.value = 10; s.dispatchEvent(new Event('input'));
    const a = top.style.clipPath;
    s.value = 90; s.dispatchEvent(new Event('input'));
    const b = top.style.clipPath;
    const moved = a !== b && a !== '' && b !== '';
    ok = ok && moved;
    lines.push('slider ' + s.dataset.name + (moved ? ' moves' : ' does not move'));
  }
  for (const s of document.querySelectorAll('input.slider')) {
    s.value = 50; s.dispatchEvent(new Event('input'));
  }
  for (const t of document.querySelectorAll('button.toggle')) {
    const figure = t.closest('figure');
    const map = figure.querySelector('img.map');
    const top = figure.querySelector('img.top');
    t.click();
    const r = map.getBoundingClientRect();
    const shown = !map.hidden && top.hidden && map.naturalWidth > 0 && r.width > 0;
    t.click();
    const restored = map.hidden && !top.hidden;
    ok = ok && shown && restored;
    lines.push('toggle ' + t.dataset.name + (shown ? ' swaps' : ' does not swap')
      + (restored ? '' : ', not restored'));
  }
  const boxes = [];
  for (const el of document.querySelectorAll('img, .chart')) {
    const r = el.getBoundingClientRect();
    const loaded = el.tagName !== 'IMG' || (el.complete && el.naturalWidth > 0);
    const sized = el.hidden || (r.width > 0 && r.height > 0);
    ok = ok && loaded && sized;
    if (!loaded || !sized) lines.push('empty: ' + (el.alt || el.id || el.tagName));
    if (el.classList.contains('chart')) {
      boxes.push([r.left + scrollX, r.top + scrollY, r.width, r.height].map(Math.round));
    }
  }
  lines.push(ok ? 'pass' : 'fail');
  const out = document.getElementById('selftest');
  out.dataset.status = ok ? 'pass' : 'fail';
  out.dataset.charts = JSON.stringify(boxes);
  out.textContent = lines.join('\n');
}
if (location.hash === '#selftest') {
  if (document.readyState === 'complete') selftest();
  else window.addEventListener('load', () => selftest());
}
"#;

impl Page {
    /// The page as one HTML document.
    pub fn html(&self) -> String {
        let mut out = String::new();
        let title = escape(&self.title);
        let _ = write!(
            out,
            "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <title>{title}</title><style>{STYLE}</style></head><body>\n\
             <h1>{title}</h1><p class=\"subtitle\">{}</p>\n",
            escape(&self.subtitle)
        );
        for table in self.tables.iter().filter(|t| !t.folded) {
            table.write(&mut out);
        }
        for picture in &self.pictures {
            let caption = escape(&picture.caption);
            let _ = writeln!(
                out,
                "<figure><figcaption>{caption}</figcaption><img class=\"chart\" alt=\"{caption}\" \
                 src=\"{}\"></figure>",
                png_uri(&picture.png)
            );
        }
        if !self.comparisons.is_empty() {
            out.push_str(
                "<h2>Each method against the reference</h2>\n<p>Drag the slider: the method \
                 is left of the line, the reference right of it. The error map is red where \
                 the method is too bright, blue where it is too dark, grey where the metrics \
                 leave the pixel out.</p>\n<div class=\"comparisons\">\n",
            );
            for c in &self.comparisons {
                c.write(&mut out);
            }
            out.push_str("</div>\n");
        }
        for table in self.tables.iter().filter(|t| t.folded) {
            let _ = write!(
                out,
                "<details><summary>{}</summary>",
                escape(&table.caption)
            );
            table.write(&mut out);
            out.push_str("</details>\n");
        }
        for (i, chart) in self.bars.iter().enumerate() {
            chart.write(&mut out, i);
        }
        for (i, chart) in self.lines.iter().enumerate() {
            chart.write(&mut out, i);
        }
        self.settings_table(&mut out);
        let _ = write!(
            out,
            "<pre id=\"selftest\" data-status=\"not run\"></pre>\n<script>{SCRIPT}</script>\n\
             </body></html>\n"
        );
        out
    }

    fn settings_table(&self, out: &mut String) {
        if self.settings.is_empty() {
            return;
        }
        out.push_str("<details><summary>Settings</summary><table id=\"settings\">\n");
        for (name, value) in &self.settings {
            let _ = writeln!(
                out,
                "<tr><th>{}</th><td class=\"text\">{}</td></tr>",
                escape(name),
                escape(value)
            );
        }
        out.push_str("</table></details>\n");
    }
}

impl Table {
    fn write(&self, out: &mut String) {
        let _ = write!(
            out,
            "<table><caption>{}</caption>\n<tr>",
            escape(&self.caption)
        );
        for name in &self.header {
            let _ = write!(out, "<th>{}</th>", escape(name));
        }
        out.push_str("</tr>\n");
        for row in &self.rows {
            out.push_str("<tr>");
            for cell in row {
                match cell {
                    Cell::Text(text) => {
                        let _ = write!(out, "<td class=\"text\">{}</td>", escape(text));
                    }
                    Cell::Number {
                        value: Some(v),
                        decimals,
                        signed,
                    } => {
                        let shown = match signed {
                            true => format!("{v:+.decimals$}"),
                            false => format!("{v:.decimals$}"),
                        };
                        let _ = write!(out, "<td data-value=\"{v:?}\">{shown}</td>");
                    }
                    Cell::Number { value: None, .. } => out.push_str("<td>-</td>"),
                }
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</table>\n");
    }
}

/// Width of the charts' drawing, CSS pixels.
const CHART_WIDTH: f64 = 720.0;

impl BarChart {
    fn write(&self, out: &mut String, index: usize) {
        let (label_width, row) = (180.0, 22.0);
        let height = row * self.bars.len().max(1) as f64 + 30.0;
        let most = self.bars.iter().map(|b| b.1).fold(0.0, f64::max);
        let scale = if most > 0.0 {
            (CHART_WIDTH - label_width - 90.0) / most
        } else {
            0.0
        };
        let _ = writeln!(
            out,
            "<figure><figcaption>{}</figcaption><svg class=\"chart\" id=\"bars-{index}\" \
             width=\"{CHART_WIDTH}\" height=\"{height}\" xmlns=\"http://www.w3.org/2000/svg\" \
             font-size=\"12\">",
            escape(&self.title)
        );
        for (i, (label, value)) in self.bars.iter().enumerate() {
            let y = 10.0 + row * i as f64;
            let width = (value * scale).max(1.0);
            let _ = writeln!(
                out,
                "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>\
                 <rect x=\"{label_width}\" y=\"{y}\" width=\"{width:.1}\" height=\"{}\" \
                 fill=\"#1f77b4\"/><text x=\"{:.1}\" y=\"{}\">{value:.3} {}</text>",
                label_width - 6.0,
                y + 14.0,
                escape(label),
                row - 6.0,
                label_width + width + 4.0,
                y + 14.0,
                escape(&self.unit)
            );
        }
        out.push_str("</svg></figure>\n");
    }
}

impl LineChart {
    fn write(&self, out: &mut String, index: usize) {
        let (width, height, margin) = (CHART_WIDTH, 300.0, 50.0);
        let points = self.series.iter().flat_map(|s| &s.points);
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, 0.0f64, f64::MIN);
        for &(x, y) in points {
            (x0, x1, y1) = (x0.min(x), x1.max(x), y1.max(y));
            y0 = y0.min(y);
        }
        if x0 > x1 {
            (x0, x1, y1) = (0.0, 1.0, 1.0);
        }
        let (dx, dy) = ((x1 - x0).max(1e-12), (y1 - y0).max(1e-12));
        let at = |(x, y): (f64, f64)| {
            let px = margin + (x - x0) / dx * (width - 2.0 * margin);
            let py = height - margin - (y - y0) / dy * (height - 2.0 * margin);
            (px, py)
        };
        let _ = write!(
            out,
            "<figure><figcaption>{}</figcaption><svg class=\"chart\" id=\"lines-{index}\" \
             width=\"{width}\" height=\"{height}\" xmlns=\"http://www.w3.org/2000/svg\" \
             font-size=\"12\">\n<rect x=\"{margin}\" y=\"{margin}\" width=\"{}\" height=\"{}\" \
             fill=\"none\" stroke=\"#888\"/>\n<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">\
             {}</text><text x=\"12\" y=\"{}\" transform=\"rotate(-90 12 {})\" \
             text-anchor=\"middle\">{}</text><text x=\"{margin}\" y=\"{}\">{x0}</text>\
             <text x=\"{}\" y=\"{}\" text-anchor=\"end\">{x1}</text><text x=\"{}\" y=\"{}\" \
             text-anchor=\"end\">{y1:.3}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">\
             {y0:.3}</text>\n",
            escape(&self.title),
            width - 2.0 * margin,
            height - 2.0 * margin,
            width / 2.0,
            height - 10.0,
            escape(&self.x_label),
            height / 2.0,
            height / 2.0,
            escape(&self.y_label),
            height - margin + 16.0,
            width - margin,
            height - margin + 16.0,
            margin - 4.0,
            margin + 4.0,
            margin - 4.0,
            height - margin,
        );
        for (i, series) in self.series.iter().enumerate() {
            let ([r, g, b], points, name) = (series.rgb, &series.points, &series.name);
            let path: Vec<String> = points
                .iter()
                .map(|&p| {
                    let (x, y) = at(p);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            let color = format!("rgb({r},{g},{b})");
            let _ = writeln!(
                out,
                "<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"2\" points=\"{}\"/>\
                 <text x=\"{}\" y=\"{}\" fill=\"{color}\">{}</text>",
                path.join(" "),
                width - margin + 4.0 - 44.0,
                margin + 14.0 * (i + 1) as f64,
                escape(name)
            );
        }
        out.push_str("</svg></figure>\n");
    }
}

impl Comparison {
    fn write(&self, out: &mut String) {
        let name = escape(&self.name);
        let method = png_uri(&self.method);
        // The error map is an image of its own, hidden until toggled: the page's load
        // event then covers it, so nothing is decoded after the page has loaded.
        let map = self
            .error_map
            .as_ref()
            .map(|png| {
                format!(
                    "<img class=\"map\" alt=\"{name} error map\" src=\"{}\" hidden>",
                    png_uri(png)
                )
            })
            .unwrap_or_default();
        let _ = write!(
            out,
            "<figure><figcaption>{name} (left of the line) against the reference (right)\
             </figcaption><div class=\"ab\"><img class=\"bottom\" alt=\"reference\" src=\"{}\">\
             <img class=\"top\" alt=\"{name}\" src=\"{method}\">{map}</div>\n\
             <input class=\"slider\" type=\"range\" min=\"0\" max=\"100\" value=\"50\" \
             data-name=\"{name}\" aria-label=\"{name} against the reference\">",
            png_uri(&self.reference)
        );
        if self.error_map.is_some() {
            let _ = write!(
                out,
                "<button class=\"toggle\" type=\"button\" data-name=\"{name}\">show error map\
                 </button>"
            );
        }
        out.push_str("</figure>\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_standard_alphabet_and_padding() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe]), "//4=");
    }

    #[test]
    fn strings_from_the_run_are_escaped_everywhere() {
        let hostile = "<script>alert('x')</script>&\"";
        let page = Page {
            title: hostile.into(),
            subtitle: hostile.into(),
            settings: vec![(hostile.into(), hostile.into())],
            tables: vec![Table {
                caption: hostile.into(),
                header: vec![hostile.into()],
                rows: vec![vec![Cell::Text(hostile.into())]],
                folded: true,
            }],
            bars: vec![BarChart {
                title: hostile.into(),
                unit: hostile.into(),
                bars: vec![(hostile.into(), 1.0)],
            }],
            lines: vec![LineChart {
                title: hostile.into(),
                x_label: hostile.into(),
                y_label: hostile.into(),
                series: vec![Series {
                    name: hostile.into(),
                    rgb: [0, 0, 0],
                    points: vec![(0.0, 1.0)],
                }],
            }],
            pictures: vec![],
            comparisons: vec![Comparison {
                name: hostile.into(),
                ..Comparison::default()
            }],
        };
        let html = page.html();
        // The page's own script is the only one.
        assert_eq!(html.matches("<script>").count(), 1);
        assert!(!html.contains("alert('x')"));
        assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;&amp;&quot;"));
    }

    #[test]
    fn number_cells_keep_their_exact_value() {
        let table = Table {
            caption: "errors".into(),
            header: vec!["rmse".into(), "bias".into(), "none".into()],
            rows: vec![vec![
                Cell::number(Some(0.0263571), 4),
                Cell::signed(Some(0.007), 3),
                Cell::number(None, 2),
            ]],
            folded: false,
        };
        let mut out = String::new();
        table.write(&mut out);
        assert!(
            out.contains("<td data-value=\"0.0263571\">0.0264</td>"),
            "{out}"
        );
        assert!(
            out.contains("<td data-value=\"0.007\">+0.007</td>"),
            "{out}"
        );
        assert!(out.contains("<td>-</td>"), "{out}");
    }

    #[test]
    fn the_page_needs_no_network() {
        let page = Page {
            title: "t".into(),
            comparisons: vec![Comparison {
                name: "gtao".into(),
                method: vec![1, 2, 3],
                reference: vec![4, 5, 6],
                error_map: Some(vec![7]),
            }],
            ..Page::default()
        };
        let html = page.html();
        for remote in ["http:", "https:", "//", "src=\"/"] {
            let outside = html
                .match_indices(remote)
                .filter(|(i, _)| !html[..*i].ends_with("xmlns=\""))
                .count();
            assert_eq!(outside, 0, "{remote}");
        }
        assert!(html.contains("src=\"data:image/png;base64,AQID\""));
        assert!(html.contains(
            "class=\"map\" alt=\"gtao error map\" src=\"data:image/png;base64,Bw==\" hidden"
        ));
    }
}
