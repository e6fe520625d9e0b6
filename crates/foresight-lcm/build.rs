//! Generates the Rust types of `lcm/foresight.lcm` into `OUT_DIR/lcm_types.rs`, as
//! prost-build generates protobuf types from `.proto` files: the `.lcm` file is the one
//! home of the types, and `src/types.rs` includes what this writes.
//!
//! No maintained generator of Rust from `.lcm` files exists: lcm-gen 1.5.3 (the `lcm`
//! wheel) emits C, C++, Java, Python, Lua, C# and Go; on crates.io, `lcm` 0.2.0 binds
//! LCM's C library and `lcm_gen` 0.1.1 runs a fork of lcm-gen with a Rust emitter, both
//! last released in 2017 (`cargo info lcm`, `cargo info lcm_gen`). Hence this generator.
//!
//! It parses with `src/types/schema.rs` (shared with the crate's unit tests) and writes,
//! per struct: the Rust struct, its `Wire` impl (the members in order, as lcm-gen's
//! `_encode_one` and `_decode_one`) and its `LcmMessage` impl, with the fingerprint
//! computed here; then `ALL`. How LCM members map to Rust fields is described in
//! `src/types.rs`. `src/types/fixture.lcm`, every construct that mapping covers, is
//! generated the same way into `OUT_DIR/lcm_fixture.rs` for the unit tests.

#[path = "src/types/schema.rs"]
mod schema;

use schema::{Dim, Error, File, Member, Struct, Ty, PRIMITIVES};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The `.lcm` files (from this crate, and from the workspace's root) and what each is
/// generated into.
const SOURCES: [(&str, &str, &str); 2] = [
    ("../../lcm/foresight.lcm", "lcm/foresight.lcm", "lcm_types.rs"),
    ("src/types/fixture.lcm", "crates/foresight-lcm/src/types/fixture.lcm", "lcm_fixture.rs"),
];

/// Names the generated code uses unqualified, which no struct may take.
const TAKEN: [&str; 11] =
    ["Wire", "Writer", "Reader", "DecodeError", "LcmMessage", "String", "Vec", "Option", "Result", "Default", "Self"];

/// Rust keywords: fields of these names are raw identifiers (`r#type`).
const KEYWORDS: [&str; 47] = [
    "as", "break", "const", "continue", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in", "let",
    "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct", "trait", "true", "type",
    "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try",
];

fn main() {
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    for (source, name, target) in SOURCES {
        println!("cargo:rerun-if-changed={source}");
        let text = std::fs::read_to_string(dir.join(source)).unwrap_or_else(|e| fail(&format!("{name}: {e}")));
        let code = schema::parse(&text)
            .and_then(|file| emit(&file, name))
            .unwrap_or_else(|e| fail(&format!("{name}:{}: {}", e.line, e.message)));
        let target = out.join(target);
        std::fs::write(&target, code).unwrap_or_else(|e| fail(&format!("{}: {e}", target.display())));
    }
}

/// Fails the build with `message` (cargo shows the script's stderr).
fn fail(message: &str) -> ! {
    eprintln!("error: {message}");
    std::process::exit(1)
}

/// How the members of a struct become its fields, in wire order.
enum Step<'a> {
    /// A member that is a field of its own.
    Field(&'a Member),
    /// The size member of a variable-length array: the array's length on the wire.
    Count { size: &'a Member, array: &'a Member },
    /// A `has_…` flag and the member it tells about: one `Option` field.
    Optional { flag: &'a Member, value: &'a Member },
}

fn plan(s: &Struct) -> Vec<Step<'_>> {
    let array_of = |name: &str| s.members.iter().find(|m| matches!(m.dims.first(), Some(Dim::Var(n)) if n == name));
    let mut steps = Vec::new();
    let mut i = 0;
    while i < s.members.len() {
        let m = &s.members[i];
        let value = s.members.get(i + 1).filter(|v| is_flag_of(m, v) && array_of(&v.name).is_none());
        if let Some(array) = array_of(&m.name) {
            steps.push(Step::Count { size: m, array });
        } else if let Some(value) = value {
            steps.push(Step::Optional { flag: m, value });
            i += 1;
        } else {
            steps.push(Step::Field(m));
        }
        i += 1;
    }
    steps
}

/// `boolean has_P` right before a member without dimensions named `P` or `P_…`.
fn is_flag_of(flag: &Member, value: &Member) -> bool {
    let Some(p) = flag.name.strip_prefix("has_").filter(|p| !p.is_empty()) else { return false };
    flag.ty == Ty::Primitive("boolean".into())
        && flag.dims.is_empty()
        && value.dims.is_empty()
        && (value.name == p || value.name.strip_prefix(p).is_some_and(|rest| rest.starts_with('_')))
}

/// `robot_state_t` → `RobotState`.
fn rust_name(lcm: &str) -> String {
    let base = lcm.strip_suffix("_t").filter(|b| !b.is_empty()).unwrap_or(lcm);
    let mut out = String::new();
    for word in base.split('_').filter(|w| !w.is_empty()) {
        out.push_str(&word[..1].to_uppercase());
        out.push_str(&word[1..]);
    }
    out
}

fn field_name(m: &Member) -> Result<String, Error> {
    match m.name.as_str() {
        "self" | "super" | "crate" | "Self" => Err(Error::at(m.line, format!("`{}` cannot name a Rust field", m.name))),
        k if KEYWORDS.contains(&k) => Ok(format!("r#{k}")),
        n => Ok(n.to_owned()),
    }
}

fn base_type(ty: &Ty) -> String {
    match ty {
        Ty::Primitive(p) => {
            let rust = PRIMITIVES.iter().find(|(lcm, _)| lcm == p).map(|(_, rust)| *rust);
            rust.unwrap_or_else(|| unreachable!("the parser admits only primitives: {p}")).to_owned()
        }
        Ty::Struct(name) => rust_name(name),
    }
}

/// Fixed dimensions are arrays, a variable (first) one a `Vec`.
fn rust_type(ty: &Ty, dims: &[Dim]) -> String {
    dims.iter().rev().fold(base_type(ty), |t, d| match d {
        Dim::Const(n) => format!("[{t}; {n}]"),
        Dim::Var(_) => format!("Vec<{t}>"),
    })
}

fn is_copy(file: &File, ty: &Ty, dims: &[Dim]) -> bool {
    if dims.iter().any(|d| matches!(d, Dim::Var(_))) {
        return false;
    }
    match ty {
        Ty::Primitive(p) => p != "string",
        Ty::Struct(name) => file.get(name).is_some_and(|s| s.members.iter().all(|m| is_copy(file, &m.ty, &m.dims))),
    }
}

/// Markdown of a comment line: `<`, `>`, `[` and `]` outside code spans escaped (they
/// would read as HTML or links), no code block.
fn doc_text(text: &str) -> String {
    let mut out = String::new();
    if text.starts_with("```") || text.starts_with("~~~") {
        out.push('\\');
    }
    let mut code = false;
    for c in text.chars() {
        code ^= c == '`';
        if !code && "<>[]".contains(c) {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

fn doc(out: &mut String, indent: &str, lines: &[String]) {
    for l in lines {
        let _ = writeln!(out, "{indent}///{}", if l.is_empty() { String::new() } else { format!(" {}", doc_text(l)) });
    }
}

/// One field: its name, type and documentation.
struct Field {
    name: String,
    ty: String,
    doc: Vec<String>,
}

/// A generated note, a paragraph of its own after the `.lcm` file's comment if any.
fn note(comment: &[String], text: String) -> Vec<String> {
    if comment.is_empty() {
        vec![text]
    } else {
        vec![String::new(), text]
    }
}

fn fields(steps: &[Step<'_>]) -> Result<Vec<Field>, Error> {
    let mut out = Vec::new();
    for step in steps {
        match step {
            Step::Field(m) => {
                let mut doc = m.doc.clone();
                if let Some(Dim::Var(n)) = m.dims.first() {
                    let size = steps.iter().find_map(|s| match s {
                        Step::Count { size, .. } if size.name == *n => Some(&size.doc),
                        _ => None,
                    });
                    let about =
                        size.filter(|d| !d.is_empty()).map_or_else(String::new, |d| format!(" ({})", d.join(" ")));
                    doc.extend(note(&m.doc, format!("Its length is `{n}`{about} on the wire.")));
                }
                out.push(Field { name: field_name(m)?, ty: rust_type(&m.ty, &m.dims), doc });
            }
            Step::Count { .. } => {}
            Step::Optional { flag, value } => {
                let mut doc = value.doc.clone();
                let (f, v) = (&flag.name, &value.name);
                let about = if flag.doc.is_empty() { String::new() } else { format!(" ({})", flag.doc.join(" ")) };
                doc.extend(note(
                    &value.doc,
                    format!("Sent as `{f}`{about} and `{v}`; `None` as false and a zero `{v}`."),
                ));
                out.push(Field { name: field_name(value)?, ty: format!("Option<{}>", rust_type(&value.ty, &[])), doc });
            }
        }
    }
    Ok(out)
}

fn emit(file: &File, source: &str) -> Result<String, Error> {
    let mut out = format!("// Generated by build.rs from {source}: edit the .lcm file, not this.\n");
    let mut names = std::collections::BTreeSet::new();
    for s in &file.structs {
        let name = rust_name(&s.name);
        if TAKEN.contains(&name.as_str()) || !names.insert(name.clone()) {
            return Err(Error::at(s.line, format!("`{}` would be the Rust struct `{name}`, a name taken", s.name)));
        }
        emit_struct(file, s, &mut out)?;
    }
    let _ = writeln!(out, "\n/// Every struct of `{source}`: its name and fingerprint, in the file's order.");
    let _ = writeln!(out, "pub const ALL: [(&str, u64); {}] = [", file.structs.len());
    for s in &file.structs {
        let _ = writeln!(out, "    ({0}::NAME, {0}::FINGERPRINT),", rust_name(&s.name));
    }
    out.push_str("];\n");
    Ok(out)
}

fn emit_struct(file: &File, s: &Struct, out: &mut String) -> Result<(), Error> {
    let name = rust_name(&s.name);
    let steps = plan(s);
    let fields = fields(&steps)?;
    let snake = |n: &str| !n.contains(|c: char| c.is_ascii_uppercase());
    let allow = if s.members.iter().all(|m| snake(&m.name)) { "" } else { "#[allow(non_snake_case)]\n" };
    out.push('\n');
    let mut lines = s.doc.clone();
    let qualified = file.package.as_ref().map_or_else(|| s.name.clone(), |p| format!("{p}.{}", s.name));
    lines.extend(
        [String::new(), format!("The LCM type `{qualified}`.")].into_iter().skip(usize::from(s.doc.is_empty())),
    );
    doc(out, "", &lines);
    let copy = if s.members.iter().all(|m| is_copy(file, &m.ty, &m.dims)) { "Copy, " } else { "" };
    let big = |m: &Member| m.dims.iter().any(|d| matches!(d, Dim::Const(n) if n.parse::<u32>().is_ok_and(|n| n > 32)));
    let derive_default = !s.members.iter().any(big);
    let default = if derive_default { "Default, " } else { "" };
    let _ = writeln!(out, "#[derive(Debug, Clone, {copy}{default}PartialEq)]\n{allow}pub struct {name} {{");
    for f in &fields {
        doc(out, "    ", &f.doc);
        let _ = writeln!(out, "    pub {}: {},", f.name, f.ty);
    }
    out.push_str("}\n");
    emit_consts(s, &name, out);
    if !derive_default {
        emit_default(&steps, &name, out)?;
    }
    emit_wire(&steps, &name, allow, out)?;
    let fingerprint = file.fingerprint(s);
    let _ = write!(
        out,
        "\nimpl LcmMessage for {name} {{
    const NAME: &'static str = \"{}\";
    const FINGERPRINT: u64 = {fingerprint:#018x};
    fn encode(&self) -> Vec<u8> {{
        encode_message(self)
    }}
    fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {{
        decode_message(bytes)
    }}
}}\n",
        s.name
    );
    Ok(())
}

fn emit_consts(s: &Struct, name: &str, out: &mut String) {
    if s.consts.is_empty() {
        return;
    }
    let upper = s.consts.iter().all(|c| !c.name.contains(|c: char| c.is_ascii_lowercase()));
    let allow = if upper { "" } else { "#[allow(non_upper_case_globals)]\n" };
    let _ = writeln!(out, "\n{allow}impl {name} {{");
    for c in &s.consts {
        doc(out, "    ", &c.doc);
        let value = match c.ty.as_str() {
            "float" => format!("{:?}", c.value.parse::<f32>().expect("checked by parse")),
            "double" => format!("{:?}", c.value.parse::<f64>().expect("checked by parse")),
            _ => c.value.parse::<i64>().expect("checked by parse").to_string(),
        };
        let _ = writeln!(out, "    pub const {}: {} = {value};", c.name, base_type(&Ty::Primitive(c.ty.clone())));
    }
    out.push_str("}\n");
}

/// `Default` by hand, for a struct with an array longer than the standard library's
/// `Default` for arrays goes (32).
fn emit_default(steps: &[Step<'_>], name: &str, out: &mut String) -> Result<(), Error> {
    let _ = writeln!(out, "\nimpl Default for {name} {{\n    fn default() -> Self {{\n        Self {{");
    for step in steps {
        let (m, value) = match step {
            Step::Field(m) => (
                m,
                m.dims.iter().rev().fold("Default::default()".to_owned(), |inner, d| match d {
                    Dim::Const(_) => format!("std::array::from_fn(|_| {inner})"),
                    Dim::Var(_) => "Vec::new()".to_owned(),
                }),
            ),
            Step::Optional { value, .. } => (value, "None".to_owned()),
            Step::Count { .. } => continue,
        };
        let _ = writeln!(out, "            {}: {value},", field_name(m)?);
    }
    out.push_str("        }\n    }\n}\n");
    Ok(())
}

/// The members in order, fields through their `Wire` impls, a variable-length array's
/// length at its size member's place.
fn emit_wire(steps: &[Step<'_>], name: &str, allow: &str, out: &mut String) -> Result<(), Error> {
    let (mut put, mut get, mut make) = (String::new(), String::new(), Vec::new());
    for step in steps {
        match step {
            Step::Field(m) => {
                let (f, ty) = (field_name(m)?, rust_type(&m.ty, &m.dims));
                if let Some(Dim::Var(n)) = m.dims.first() {
                    let _ = writeln!(put, "        for v in &self.{f} {{\n            v.put(w);\n        }}");
                    let each = format!("(0..m_{n}).map(|_| Wire::get(r, \"{}\")).collect::<Result<_, _>>()?", m.name);
                    let _ = writeln!(get, "        let m_{}: {ty} = {each};", m.name);
                } else {
                    let _ = writeln!(put, "        self.{f}.put(w);");
                    let _ = writeln!(get, "        let m_{}: {ty} = Wire::get(r, \"{}\")?;", m.name, m.name);
                }
                make.push(format!("{f}: m_{}", m.name));
            }
            Step::Count { size, array } => {
                let ty = base_type(&size.ty);
                // The size member's type bounds the array: a longer one is a caller's bug,
                // never a silently wrapped count (the messages' arrays are bounded by the
                // service's caps, far below `int32_t`).
                let _ = writeln!(
                    put,
                    "        {ty}::try_from(self.{0}.len()).expect(\"`{0}` longer than `{1}` counts\").put(w);",
                    field_name(array)?,
                    size.name
                );
                let _ = writeln!(get, "        let m_{0} = r.count::<{ty}>(\"{0}\")?;", size.name);
            }
            Step::Optional { value, .. } => {
                let (f, ty) = (field_name(value)?, rust_type(&value.ty, &[]));
                let _ = writeln!(put, "        self.{f}.put(w);");
                let _ = writeln!(get, "        let m_{0}: Option<{ty}> = Wire::get(r, \"{0}\")?;", value.name);
                make.push(format!("{f}: m_{}", value.name));
            }
        }
    }
    let (w, r) = if steps.is_empty() { ("_w", "_r") } else { ("w", "r") };
    let _ = write!(
        out,
        "\n{allow}impl Wire for {name} {{
    fn put(&self, {w}: &mut Writer) {{
{put}    }}
    fn get({r}: &mut Reader<'_>, _field: &'static str) -> Result<Self, DecodeError> {{
{get}        Ok(Self {{ {} }})
    }}
}}\n",
        make.join(", ")
    );
    Ok(())
}
