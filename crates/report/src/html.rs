//! HTML building blocks: a page (with the animation player's script), figures with
//! captions, escaping.

pub(crate) fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The robot player every report page carries (`gaitlabPlayer`).
pub(crate) const PLAYER_JS: &str = include_str!("player.js");

pub(crate) fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}table{{border-collapse:collapse}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}th{{background:#eee}}img{{width:100%}}pre{{background:#f6f6f6;padding:8px;overflow:auto;max-height:300px}}</style>\n<script>{PLAYER_JS}</script></head>\n<body><h1>{t}</h1>\n{body}\n</body></html>\n",
        t = html_escape(title)
    )
}

pub(crate) fn figures_html(figures: &[(&str, &str)]) -> String {
    figures
        .iter()
        .map(|(file, caption)| {
            format!(
                "<figure><img src=\"{file}\" alt=\"{c}\"><figcaption>{c}</figcaption></figure>\n",
                c = html_escape(caption)
            )
        })
        .collect()
}

/// The error display of a page: script errors are written into it (tests read it).
pub(crate) const ERRORS_HTML: &str = "<div id=\"errors\" style=\"color:#b00\"></div><script>window.onerror = function (m) { document.getElementById('errors').textContent += 'script error: ' + m + ' '; };</script>\n";
