//! WGSL to GLSL, line by line, for the subset octomarch's shaders are written in: `fn` signatures,
//! `let`/`var`/`const` declarations with their types, struct fields, type names, `select` and
//! `bitcast`. The formulas are written once, in WGSL; the exported Shadertoy shader is this
//! translation of the same text.

/// GLSL twins of the WGSL built-ins the subset uses that GLSL spells otherwise.
pub(crate) const GLSL_HELPERS: &str = "\
float sel(float f, float t, bool c) { return c ? t : f; }
vec2 sel(vec2 f, vec2 t, bool c) { return c ? t : f; }
vec3 sel(vec3 f, vec3 t, bool c) { return c ? t : f; }
uint sel(uint f, uint t, bool c) { return c ? t : f; }
";

/// The GLSL of WGSL `source` (see the module's doc for the subset).
pub(crate) fn to_glsl(source: &str) -> String {
    let mut out = String::with_capacity(source.len() + source.len() / 8);
    let mut in_struct = false;
    for line in source.lines() {
        let indent = &line[..line.len() - line.trim_start().len()];
        let body = line.trim();
        let translated = if body.starts_with("//") || body.is_empty() {
            body.to_string()
        } else if let Some(rest) = body.strip_prefix("struct ") {
            in_struct = true;
            format!("struct {rest}")
        } else if in_struct && body == "}" {
            in_struct = false;
            "};".to_string()
        } else if in_struct {
            field(body)
        } else if let Some(rest) = body.strip_prefix("fn ") {
            signature(rest)
        } else if let Some(rest) = body.strip_prefix("const ") {
            format!("const {}", declaration(rest))
        } else {
            statement(body)
        };
        out.push_str(indent);
        out.push_str(&types(&translated));
        out.push('\n');
    }
    out
}

/// `name: T,` → `T name;`
fn field(body: &str) -> String {
    let body = body.trim_end_matches(',');
    match body.split_once(':') {
        Some((name, ty)) => format!("{} {};", ty.trim(), name.trim()),
        None => body.to_string(),
    }
}

/// `name(a: A, b: B) -> R {` → `R name(A a, B b) {`
fn signature(rest: &str) -> String {
    let (head, ret) = match rest.split_once("->") {
        Some((h, r)) => (h.trim(), r.trim_end_matches('{').trim()),
        None => (rest.trim_end_matches('{').trim(), "void"),
    };
    let Some((name, args)) = head.split_once('(') else { return rest.to_string() };
    let args = args.trim_end_matches(')');
    let args: Vec<String> = args
        .split(',')
        .filter(|a| !a.trim().is_empty())
        .map(|a| match a.split_once(':') {
            Some((n, t)) => format!("{} {}", t.trim(), n.trim()),
            None => a.trim().to_string(),
        })
        .collect();
    format!("{ret} {name}({}) {{", args.join(", "))
}

/// `name: T = e;` → `T name = e;`
fn declaration(rest: &str) -> String {
    match rest.split_once(':') {
        Some((name, tail)) if !name.contains(['(', ' ']) => match tail.split_once('=') {
            Some((ty, value)) => format!("{} {} ={}", ty.trim(), name.trim(), value),
            None => format!("{} {}", tail.trim().trim_end_matches(';'), name.trim()) + ";",
        },
        _ => rest.to_string(),
    }
}

/// Declarations anywhere in a statement (`for (var i: u32 = 0u; …`), `select` and `bitcast`.
fn statement(body: &str) -> String {
    let mut s = body.to_string();
    for keyword in ["let ", "var "] {
        let mut from = 0;
        while let Some(at) = s[from..].find(keyword).map(|a| a + from) {
            if at > 0 && is_ident(s.as_bytes()[at - 1]) {
                from = at + keyword.len();
                continue;
            }
            let rest = declaration(&s[at + keyword.len()..]);
            s = format!("{}{}", &s[..at], rest);
            from = at;
        }
    }
    replace_word(&replace_word(&s, "select(", "sel("), "bitcast<u32>(", "floatBitsToUint(")
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// `from` replaced where it starts a word.
fn replace_word(s: &str, from: &str, to: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(at) = rest.find(from) {
        let starts_word = at == 0 || !is_ident(rest.as_bytes()[at - 1]);
        out.push_str(&rest[..at]);
        out.push_str(if starts_word { to } else { from });
        rest = &rest[at + from.len()..];
    }
    out.push_str(rest);
    out
}

/// WGSL type names as GLSL's.
fn types(s: &str) -> String {
    let mut s = s.to_string();
    for (w, g) in [("vec2<f32>", "vec2"), ("vec3<f32>", "vec3"), ("vec4<f32>", "vec4"), ("vec3<bool>", "bvec3")] {
        s = s.replace(w, g);
    }
    for (w, g) in [("f32", "float"), ("u32", "uint"), ("i32", "int")] {
        s = replace_whole(&s, w, g);
    }
    s
}

/// `from` replaced where it is a whole identifier.
fn replace_whole(s: &str, from: &str, to: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = String::with_capacity(s.len());
    let mut i = 0;
    while let Some(at) = s[i..].find(from).map(|a| a + i) {
        let end = at + from.len();
        let whole = (at == 0 || !is_ident(bytes[at - 1])) && (end == s.len() || !is_ident(bytes[end]));
        out.push_str(&s[i..at]);
        out.push_str(if whole { to } else { from });
        i = end;
    }
    out.push_str(&s[i..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_subset_translates() {
        let wgsl = "fn f(p: vec3<f32>, k: f32) -> f32 {\n    let a: f32 = select(1.0, -1.0, k < 0.0);\n    for (var i: u32 = 0u; i < 3u; i = i + 1u) {\n        var q: vec3<f32> = p * f32(i);\n    }\n    return a;\n}\nconst N: u32 = 2u;\nstruct S {\n    a: f32,\n    b: vec3<f32>,\n}\n";
        let glsl = to_glsl(wgsl);
        let want = "float f(vec3 p, float k) {\n    float a = sel(1.0, -1.0, k < 0.0);\n    for (uint i = 0u; i < 3u; i = i + 1u) {\n        vec3 q = p * float(i);\n    }\n    return a;\n}\nconst uint N = 2u;\nstruct S {\n    float a;\n    vec3 b;\n};\n";
        assert_eq!(glsl, want);
    }
}
