//! A self-contained HTML report: tables and PNG figures embedded as `data:` URIs, so the
//! one file opens in any browser, offline, mailed or moved.
//!
//! ```
//! use hemiprint::report::{base64, escape};
//! assert_eq!(base64(b"Man"), "TWFu");
//! assert_eq!(base64(b"Ma"), "TWE=");
//! assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
//! ```
//!
//! References: RFC 4648 section 4 (base64), RFC 2397 (the `data:` URL scheme).

use crate::report::ReportError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A figure of the report: a PNG file and its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct HtmlFigure {
    /// The PNG file (read and embedded).
    pub file: PathBuf,
    /// Caption.
    pub caption: String,
}

/// A table of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct HtmlTable {
    /// Heading.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl HtmlTable {
    /// A table titled `title` with the column names `header`.
    pub fn new(title: impl Into<String>, header: &[&str], rows: Vec<Vec<String>>) -> HtmlTable {
        HtmlTable {
            title: title.into(),
            header: header.iter().map(|s| s.to_string()).collect(),
            rows,
        }
    }
}

/// Base64 of `bytes` with padding (RFC 4648, section 4).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// `text` with the HTML special characters escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Writes the report to `file`: title, introduction, tables, then figures (each an `<img
/// class="figure">` with its PNG embedded, and its caption). A small script marks each
/// image `data-loaded="yes"` (decoded, `naturalWidth > 0`) or `"no"` after the page's
/// load event, and the body `data-figures-loaded="N"`.
pub fn write_html(
    file: &Path,
    title: &str,
    intro: &str,
    tables: &[HtmlTable],
    figures: &[HtmlFigure],
) -> Result<(), ReportError> {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1600px}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:2px 8px;text-align:right}}\
         td:first-child,th:first-child{{text-align:left}}img.figure{{max-width:100%;border:1px solid #ddd}}\
         figure{{margin:1.5em 0}}</style>\n</head>\n<body>\n<h1>{}</h1>\n<p>{}</p>\n",
        escape(title),
        escape(title),
        escape(intro)
    );
    for t in tables {
        let _ = write!(html, "<h2>{}</h2>\n<table>\n<tr>", escape(&t.title));
        for h in &t.header {
            let _ = write!(html, "<th>{}</th>", escape(h));
        }
        html.push_str("</tr>\n");
        for r in &t.rows {
            html.push_str("<tr>");
            for c in r {
                let _ = write!(html, "<td>{}</td>", escape(c));
            }
            html.push_str("</tr>\n");
        }
        html.push_str("</table>\n");
    }
    html.push_str("<h2>Figures</h2>\n");
    for f in figures {
        let bytes = std::fs::read(&f.file).map_err(|e| ReportError {
            file: f.file.clone(),
            message: e.to_string(),
        })?;
        let name = f
            .file
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let _ = writeln!(
            html,
            "<figure><img class=\"figure\" alt=\"{}\" src=\"data:image/png;base64,{}\">\
             <figcaption>{}</figcaption></figure>",
            escape(&name),
            base64(&bytes),
            escape(&f.caption)
        );
    }
    // Marks every image once the page has loaded (a headless browser's DOM dump then says
    // which figures decoded: data-loaded="yes" or "no").
    html.push_str(
        "<script>window.addEventListener('load',function(){var n=0;\
         for(var i of document.images){var ok=i.complete&&i.naturalWidth>0;\
         i.setAttribute('data-loaded',ok?'yes':'no');if(ok)n++;}\
         document.body.setAttribute('data-figures-loaded',String(n));});</script>\n",
    );
    html.push_str("</body>\n</html>\n");
    std::fs::write(file, html).map_err(|e| ReportError {
        file: file.to_path_buf(),
        message: e.to_string(),
    })
}
