//! `cargo lagrange fmu MODEL …`: the model as an FMI 3.0 Functional Mock-up Unit.
//!
//! The command writes a small crate under `target/lagrange-fmu/<package>/<model>/`: a `cdylib`
//! whose root invokes `lagrange_fmi::export!` for the model with its start values, and a
//! binary that writes the model description from the same values (so the two cannot differ).
//! It builds both (the library for `--target` if given), runs the binary, and zips
//! `modelDescription.xml` and `binaries/<platform>/<Model>.<so|dylib|dll>` into `<Model>.fmu`.

use std::hash::{Hash, Hasher};
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use proc_macro2::TokenStream;
use quote::quote;

use crate::study::{locate, quoted, release_runners, runner_target_dir, Located};

/// The lagrange-fmi crate the FMU's crate depends on: the one this command was built with.
const FMI_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fmi");

/// `cargo lagrange fmu MODEL …`: an FMI 3.0 FMU (Model Exchange and Co-Simulation) of a
/// generated model, with its parameters' start values.
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct FmuArgs {
    /// The model, by its declared name (`SimplePendulum`).
    pub model: String,
    /// A parameter's start value, `NAME=VALUE` (repeatable; `--set m=1,l=2` sets several);
    /// every parameter needs one.
    #[arg(long = "set", value_name = "NAME=VALUE", value_delimiter = ',')]
    pub set: Vec<String>,
    /// A JSON file of parameter values, `{"m": 1.0, "l": 2.0}`, read before `--set`.
    #[arg(long, value_name = "FILE")]
    pub parameters: Option<PathBuf>,
    /// A start value of the state, `NAME=VALUE`: a coordinate or its rate (`theta.dot=0.1`);
    /// those not given start at the model's operating point (0 without one).
    #[arg(long = "initial", value_name = "NAME=VALUE", value_delimiter = ',')]
    pub initial: Vec<String>,
    /// An input's start value, `NAME=VALUE`; by default its operating-point value (0 without
    /// one).
    #[arg(long = "input", value_name = "NAME=VALUE", value_delimiter = ',')]
    pub inputs: Vec<String>,
    /// The relative tolerance of a Co-Simulation step (the absolute one is a hundredth of it),
    /// unless the importer sets one; also the default experiment's.
    #[arg(long, default_value = "1e-10", value_name = "TOLERANCE")]
    pub tolerance: f64,
    /// The default experiment's stop time.
    #[arg(long, value_name = "TIME")]
    pub stop_time: Option<f64>,
    /// Build the binary for this Rust target triple (`aarch64-apple-darwin`) instead of this
    /// machine's, for a cross build (its toolchain must be installed).
    #[arg(long, value_name = "TRIPLE")]
    pub target: Option<String>,
    /// The directory the FMU is written to (created if missing).
    #[arg(long, default_value = "fmu")]
    pub out: PathBuf,
}

/// `NAME=VALUE` pairs from `--set`-style arguments.
fn assignments(flag: &str, texts: &[String]) -> Result<Vec<(String, f64)>> {
    texts.iter().map(|text| lagrange_study::parse_flag_assignment(flag, text)).collect()
}

/// The parameters of a `--parameters` JSON file, in its order.
fn parameters_file(path: &Path) -> Result<Vec<(String, f64)>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    let Some(object) = value.as_object() else { bail!("{} is not a JSON object of parameter values", path.display()) };
    object
        .iter()
        .map(|(name, value)| match value.as_f64() {
            Some(number) => Ok((name.clone(), number)),
            None => bail!("{}: `{name}` is {value}, not a number", path.display()),
        })
        .collect()
}

/// A number as a Rust expression.
fn number(value: f64) -> TokenStream {
    let literal = proc_macro2::Literal::f64_suffixed(value.abs());
    if value.is_sign_negative() {
        quote!(-#literal)
    } else {
        quote!(#literal)
    }
}

fn pairs(values: &[(String, f64)]) -> TokenStream {
    let entries = values.iter().map(|(name, value)| {
        let value = number(*value);
        quote!((#name, #value))
    });
    quote!(&[#(#entries),*])
}

/// The FMU crate's `lib.rs`: the export constant and the C API.
fn library_source(arguments: &FmuArgs, located: &Located, values: &Values, token: &str) -> Result<String> {
    let path = model_path(located)?;
    let model = &located.model;
    let (parameters, initial, inputs) = (pairs(&values.parameters), pairs(&values.initial), pairs(&values.inputs));
    let tolerance = number(arguments.tolerance);
    let stop_time = match arguments.stop_time {
        Some(stop) => {
            let stop = number(stop);
            quote!(::core::option::Option::Some(#stop))
        }
        None => quote!(::core::option::Option::None),
    };
    let names = model
        .parameters
        .iter()
        .chain(&model.coordinates)
        .chain(&model.inputs)
        .map(|declaration| (declaration.name.clone(), declaration.docs.clone()))
        .chain(model.outputs.iter().map(|output| (output.name.clone(), output.docs.clone())))
        .chain(
            model
                .formulation
                .constraints
                .iter()
                .map(|constraint| (format!("lambda.{}", constraint.name), constraint.docs.clone())),
        )
        .filter(|(_, docs)| !docs.is_empty())
        .map(|(name, docs)| quote!((#name, #docs)));
    let model_docs = &model.docs;
    let doc = format!(" Written by `cargo lagrange fmu`: the FMI 3.0 FMU of `{}`.", model.name);
    let file: syn::File = syn::parse_quote! {
        #![doc = #doc]

        /// The FMU's start values, documentation and instantiation token.
        pub const EXPORT: ::lagrange_fmi::Export = ::lagrange_fmi::Export {
            assignments: ::lagrange_fmi::Assignments {
                parameters: #parameters,
                initial: #initial,
                inputs: #inputs,
                tolerance: #tolerance,
                stop_time: #stop_time,
            },
            documentation: ::lagrange_fmi::Documentation { model: #model_docs, names: &[#(#names),*] },
            token: #token,
        };

        /// The model.
        pub type Model = #path;

        ::lagrange_fmi::export!(Model, EXPORT);
    };
    Ok(prettyplease::unparse(&file))
}

/// The model's path through the FMU crate's `models` dependency.
fn model_path(located: &Located) -> Result<syn::Path> {
    let library = located.package.library.as_ref().map(|library| format!("{}::", library.0));
    let local = match library.as_deref().and_then(|prefix| located.path.strip_prefix(prefix)) {
        Some(rest) => format!("::models::{rest}"),
        None => located.path.clone(),
    };
    syn::parse_str::<syn::Path>(&local)
        .with_context(|| format!("`{local}` is not a Rust path the FMU's crate can name"))
}

/// The describing binary: writes the model description to its first argument, for the model
/// identifier of its second.
fn describe_source(library: &str) -> String {
    let library = syn::Ident::new(library, proc_macro2::Span::call_site());
    let file: syn::File = syn::parse_quote! {
        //! Written by `cargo lagrange fmu`: writes the FMU's `modelDescription.xml`.

        fn main() -> ::std::process::ExitCode {
            let arguments: ::std::vec::Vec<::std::string::String> = ::std::env::args().collect();
            let (::core::option::Option::Some(out), ::core::option::Option::Some(identifier)) = (arguments.get(1), arguments.get(2)) else {
                ::std::eprintln!("usage: describe OUT.xml MODEL_IDENTIFIER");
                return ::std::process::ExitCode::FAILURE;
            };
            match ::lagrange_fmi::model_description::<::#library::Model>(&::#library::EXPORT, identifier) {
                ::core::result::Result::Ok(xml) => match ::std::fs::write(out, xml) {
                    ::core::result::Result::Ok(()) => ::std::process::ExitCode::SUCCESS,
                    ::core::result::Result::Err(error) => {
                        ::std::eprintln!("cannot write {out}: {error}");
                        ::std::process::ExitCode::FAILURE
                    }
                },
                ::core::result::Result::Err(error) => {
                    ::std::eprintln!("{error}");
                    ::std::process::ExitCode::FAILURE
                }
            }
        }
    };
    prettyplease::unparse(&file)
}

/// The start values by name, as given.
struct Values {
    parameters: Vec<(String, f64)>,
    initial: Vec<(String, f64)>,
    inputs: Vec<(String, f64)>,
}

/// The Rust target this machine builds for by default (`rustc -vV`'s host).
fn host_triple() -> Result<String> {
    let output = std::process::Command::new(std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into()))
        .arg("-vV")
        .output()
        .context("running `rustc -vV`")?;
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .find_map(|line| line.strip_prefix("host: ").map(str::to_owned))
        .context("`rustc -vV` names no host")
}

/// The file name a `cdylib` named `library` gets on `triple`, and the extension FMI expects.
fn shared_library(library: &str, triple: &str) -> (String, &'static str) {
    if triple.contains("windows") {
        (format!("{library}.dll"), "dll")
    } else if triple.contains("darwin") {
        (format!("lib{library}.dylib"), "dylib")
    } else {
        (format!("lib{library}.so"), "so")
    }
}

fn cargo() -> std::process::Command {
    std::process::Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

/// Builds the FMU of `arguments.model` in the workspace at `root` and returns its path.
///
/// # Errors
///
/// An unknown model, start values the model refuses (a missing parameter, an unknown name),
/// a model name that is no C identifier, a target FMI has no platform for, a failed build, and
/// failures to write.
pub fn run(root: &Path, arguments: &FmuArgs, built: crate::generate::Built) -> Result<PathBuf> {
    let located = locate(root, &arguments.model, built)?;
    let identifier = located.model.name.clone();
    if !identifier.chars().all(|character| character.is_ascii_alphanumeric() || character == '_') {
        bail!("the model name `{identifier}` is the FMU's model identifier and file name, which must be an ASCII identifier")
    }
    let host = host_triple()?;
    let triple = arguments.target.clone().unwrap_or_else(|| host.clone());
    let Some(platform) = lagrange_fmi::platform_tuple(&triple) else {
        bail!("FMI 3.0 names no platform for the target `{triple}` (x86_64, aarch64 or x86 on Linux, Windows or macOS)")
    };
    let mut parameters = match &arguments.parameters {
        Some(path) => parameters_file(path)?,
        None => Vec::new(),
    };
    parameters.extend(assignments("--set", &arguments.set)?);
    let values = Values {
        parameters,
        initial: assignments("--initial", &arguments.initial)?,
        inputs: assignments("--input", &arguments.inputs)?,
    };
    let snake = located.model.file_stem();
    let library = format!("lagrange_fmu_{snake}");
    // The token ties the description to the binary built with it: the model, where it lives
    // and its start values.
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    format!(
        "{}|{}|{:?}|{:?}|{:?}|{:?}|{:?}",
        located.path,
        located.package.manifest_dir.display(),
        values.parameters,
        values.initial,
        values.inputs,
        arguments.tolerance,
        arguments.stop_time
    )
    .hash(&mut hasher);
    let token = format!("{{lagrange-{identifier}-{:016x}}}", hasher.finish());
    let directory = root.join("target").join("lagrange-fmu").join(&located.package.name).join(&snake);
    let fmi = std::fs::canonicalize(FMI_DIR).with_context(|| {
        format!("the lagrange-fmi crate this command was built with is gone ({FMI_DIR}); reinstall cargo-lagrange")
    })?;
    let manifest = format!(
        "# Written by `cargo lagrange fmu`; rewritten when the model or its start values change.\n[package]\nname = \"lagrange-fmu-{}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[lib]\nname = \"{library}\"\ncrate-type = [\"cdylib\", \"rlib\"]\n\n[[bin]]\nname = \"{library}_describe\"\npath = \"src/describe.rs\"\n\n[dependencies]\nmodels = {{ package = \"{}\", path = {} }}\nlagrange-fmi = {{ path = {} }}\n\n# A workspace of its own, outside the model's.\n[workspace]\n",
        snake.replace('_', "-"),
        located.package.name,
        quoted(&located.package.manifest_dir),
        quoted(&fmi)
    );
    crate::generate::ensure_file_contents(&directory.join("Cargo.toml"), &manifest, false)?;
    let source = library_source(arguments, &located, &values, &token)?;
    crate::generate::ensure_file_contents(&directory.join("src").join("lib.rs"), &source, false)?;
    crate::generate::ensure_file_contents(
        &directory.join("src").join("describe.rs"),
        &describe_source(&library),
        false,
    )?;
    // The workspace's lock, so that the FMU's crate builds the versions the model's does.
    if let Ok(lock) = std::fs::read(root.join("Cargo.lock")) {
        if std::fs::read(directory.join("Cargo.lock")).map_or(true, |existing| existing != lock) {
            std::fs::write(directory.join("Cargo.lock"), lock)?;
        }
    }
    let target_dir = runner_target_dir(root);
    let release = release_runners();
    let profile = if release { "release" } else { "debug" };
    let build = |target: Option<&str>, what: &[&str]| -> Result<()> {
        let status = cargo()
            .arg("build")
            .args(release.then_some("--release"))
            .args(what)
            .args(target.map(|target| ["--target", target]).into_iter().flatten())
            .arg("--manifest-path")
            .arg(directory.join("Cargo.toml"))
            .arg("--target-dir")
            .arg(&target_dir)
            .status()
            .context("building the FMU's crate")?;
        if !status.success() {
            bail!("the FMU's crate for `{identifier}` does not build (above)")
        }
        Ok(())
    };
    let binaries = if triple == host {
        build(None, &[])?;
        target_dir.join(profile)
    } else {
        build(None, &["--bin", &format!("{library}_describe")])?;
        build(Some(&triple), &["--lib"])?;
        target_dir.join(&triple).join(profile)
    };
    let staging = directory.join("staging");
    std::fs::create_dir_all(&staging)?;
    let description = staging.join("modelDescription.xml");
    let describe = target_dir.join(profile).join(format!("{library}_describe{}", std::env::consts::EXE_SUFFIX));
    let described = std::process::Command::new(&describe)
        .arg(&description)
        .arg(&identifier)
        .output()
        .with_context(|| format!("running {}", describe.display()))?;
    if !described.status.success() {
        bail!("{}", String::from_utf8_lossy(&described.stderr).trim())
    }
    let (file, extension) = shared_library(&library, &triple);
    let binary = binaries.join(&file);
    std::fs::create_dir_all(&arguments.out)
        .with_context(|| format!("cannot create the directory {}", arguments.out.display()))?;
    let fmu = arguments.out.join(format!("{identifier}.fmu"));
    write_archive(
        &fmu,
        &[
            ("modelDescription.xml".to_owned(), description),
            (format!("binaries/{platform}/{identifier}.{extension}"), binary),
        ],
    )?;
    Ok(fmu)
}

/// A zip archive at `path` of `files` (its name inside, the file to read), deflated.
fn write_archive(path: &Path, files: &[(String, PathBuf)]) -> Result<()> {
    let out = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut archive = zip::ZipWriter::new(out);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, file) in files {
        let bytes = std::fs::read(file).with_context(|| format!("cannot read {}", file.display()))?;
        archive.start_file(name.as_str(), options).with_context(|| format!("writing {}", path.display()))?;
        archive.write_all(&bytes)?;
    }
    archive.finish().with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
