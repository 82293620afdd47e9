//! Parsing `model! { … }` tokens into a checked [`Model`].
//!
//! Two stages: `syn` reads the sections into a raw form (a syntax error stops there), then
//! lowering resolves names and checks the model, collecting every error with the span of
//! the offending token, as serde's `Ctxt` does.

use crate::expr::{Expr, Function, Matrix, Rational, Symbol};
use crate::model::{
    Analysis, Declaration, Definition, Independent, Model, Nondimensional, OperatingPoint, Unknown,
};
use proc_macro2::{Span, TokenStream};
use quote::ToTokens;
use std::collections::BTreeMap;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::spanned::Spanned;
use syn::{Attribute, Ident, Token};

/// Section keywords, for the error that lists them.
const SECTIONS: &str = "`coordinates`, `parameters`, `inputs`, `let`, `kinetic`, `potential`, `dissipation`, `forces`, `power`, `operating_point`, `independent`, `small_parameter`, `nondimensional`, `groups`, `coefficients`, `prescribed`, `speeds`, `first_order_in`, `state`, `constraints`, `rolling`, `dependent`, `period`";

/// Names with a fixed meaning in expressions.
pub(crate) const RESERVED: [&str; 8] = ["t", "pi", "sin", "cos", "tan", "exp", "ln", "sqrt"];

/// The deepest nesting a model expression may have: parentheses, brackets and braces inside
/// one another, prefix operators in a row (`- - x`), method calls in a chain (`x.sin().cos()`),
/// and function calls inside one another's arguments. Deeper input is a spanned error, so that
/// no parser or compiler stack can overflow on it.
pub const MAX_NESTING: usize = 64;

/// The most variants one `model!` may declare. Each variant is lowered with all the shared
/// sections, so the bound keeps the work linear in the size of the input.
pub const MAX_VARIANTS: usize = 64;

/// Parses and checks the body of a `model!` invocation.
///
/// Every error the model language can see is reported, all at once, as one combined
/// [`syn::Error`] whose parts carry the spans of the offending tokens.
///
/// This is [`parse_models`] for an invocation that declares one model; a family of variants is
/// an error here.
pub fn parse_model(tokens: TokenStream) -> syn::Result<Model> {
    let mut models = parse_models(tokens)?;
    match models.len() {
        1 => Ok(models.remove(0)),
        count => Err(syn::Error::new(
            Span::call_site(),
            format!("expected one model, found a family of {count} variants"),
        )),
    }
}

/// Parses and checks the body of a `model!` invocation into every model it declares: one for
/// `pub struct Name;` and its sections, or one per variant `pub struct Name { … }`: the
/// sections outside every variant and the variant's own (in its declaring block and in later
/// `Name { … }` blocks), all in source order.
///
/// Errors are reported as by [`parse_model`]; an error in a shared section is reported once,
/// not once per variant.
pub fn parse_models(tokens: TokenStream) -> syn::Result<Vec<Model>> {
    check_nesting(&tokens)?;
    let raw: RawInvocation = syn::parse2(normalize_identifiers(tokens))?;
    if let Some((attrs, name)) = raw.head {
        let sections = raw
            .items
            .into_iter()
            .map(|item| match item {
                RawItem::Shared(section) | RawItem::Own(_, section) => section,
            })
            .collect();
        return lower(RawModel {
            attrs,
            name,
            sections,
        })
        .map(|model| vec![model]);
    }
    let mut models = Vec::new();
    let mut errors: Vec<syn::Error> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut push = |error: syn::Error| {
        for part in error {
            // The spans' debug text tells two places apart; equal text means the same token.
            if seen.insert((part.to_string(), format!("{:?}", part.span()))) {
                errors.push(part);
            }
        }
    };
    for (index, variant) in raw.variants.into_iter().enumerate() {
        let sections = raw
            .items
            .iter()
            .filter_map(|item| match item {
                RawItem::Shared(section) => Some(section.clone()),
                RawItem::Own(owner, section) if *owner == index => Some(section.clone()),
                RawItem::Own(..) => None,
            })
            .collect();
        match lower(RawModel {
            attrs: variant.attrs,
            name: variant.name,
            sections,
        }) {
            Ok(model) => models.push(model),
            Err(error) => push(error),
        }
    }
    let mut errors = errors.into_iter();
    match errors.next() {
        None => Ok(models),
        Some(mut first) => {
            first.extend(errors);
            Err(first)
        }
    }
}

/// The type names an invocation declares (each identifier after a top-level `struct`), read
/// from the tokens alone: for naming models that do not parse, and for their spans.
pub fn declared_names(tokens: &TokenStream) -> Vec<(String, Span)> {
    let mut names = Vec::new();
    let mut after_struct = false;
    for token in tokens.clone() {
        match token {
            proc_macro2::TokenTree::Ident(ident) if after_struct => {
                names.push((identifier_name(&ident), ident.span()));
                after_struct = false;
            }
            proc_macro2::TokenTree::Ident(ident) => after_struct = ident == "struct",
            _ => after_struct = false,
        }
    }
    names
}

/// An identifier's name as rustc sees it: NFC-normalised (rustc normalises identifiers while
/// lexing, so a macro sees NFC; source text read by the xtask may not be), and without `r#`
/// unless it is a keyword, which only the raw form can spell.
fn identifier_name(ident: &Ident) -> String {
    use unicode_normalization::UnicodeNormalization;
    let text = ident.to_string();
    match text.strip_prefix("r#") {
        // `r#type` must stay raw: only the raw form can spell a keyword.
        Some(bare) => {
            let bare: String = bare.nfc().collect();
            if syn::parse_str::<Ident>(&bare).is_ok() {
                bare
            } else {
                format!("r#{bare}")
            }
        }
        None => text.nfc().collect(),
    }
}

/// The tokens with every identifier in the form of [`identifier_name`], so that `r#t` is `t`
/// (time) everywhere and names compare the way rustc compares them. Groups are at most
/// [`MAX_NESTING`] deep here (checked before), so the recursion is bounded.
fn normalize_identifiers(tokens: TokenStream) -> TokenStream {
    use proc_macro2::TokenTree;
    tokens
        .into_iter()
        .map(|token| match token {
            TokenTree::Ident(ident) => {
                let name = identifier_name(&ident);
                if ident == name {
                    TokenTree::Ident(ident)
                } else {
                    let normalized = match name.strip_prefix("r#") {
                        Some(keyword) => Ident::new_raw(keyword, ident.span()),
                        None => Ident::new(&name, ident.span()),
                    };
                    TokenTree::Ident(normalized)
                }
            }
            TokenTree::Group(group) => {
                let mut rebuilt = proc_macro2::Group::new(
                    group.delimiter(),
                    normalize_identifiers(group.stream()),
                );
                rebuilt.set_span(group.span());
                TokenTree::Group(rebuilt)
            }
            other => other,
        })
        .collect()
}

/// Rejects input nested more than [`MAX_NESTING`] deep, walking the tokens without recursion:
/// groups inside groups, prefix operators in a row, and method calls in a chain.
fn check_nesting(tokens: &TokenStream) -> syn::Result<()> {
    use proc_macro2::{Delimiter, TokenTree};
    let too_deep = |span: Span, what: &str| {
        syn::Error::new(span, format!("nested too deeply: more than {MAX_NESTING} {what}; name intermediate results with `let`"))
    };
    let is_prefix = |token: &TokenTree| matches!(token, TokenTree::Punct(punct) if matches!(punct.as_char(), '-' | '!' | '*' | '&'));
    let is_dot =
        |token: &TokenTree| matches!(token, TokenTree::Punct(punct) if punct.as_char() == '.');
    let mut stack: Vec<(Vec<TokenTree>, usize)> = vec![(tokens.clone().into_iter().collect(), 0)];
    while let Some((level, position)) = stack.last_mut() {
        let Some(token) = level.get(*position).cloned() else {
            stack.pop();
            continue;
        };
        let at = *position;
        *position += 1;
        match &token {
            TokenTree::Group(group) => {
                if stack.len() > MAX_NESTING {
                    return Err(too_deep(
                        group.span(),
                        "levels of parentheses, brackets or braces",
                    ));
                }
                stack.push((group.stream().into_iter().collect(), 0));
            }
            TokenTree::Punct(punct)
                if is_prefix(&token) && (at == 0 || !is_prefix(&level[at - 1])) =>
            {
                // A run of prefix operators parses recursively.
                let run = level[at..]
                    .iter()
                    .take_while(|next| is_prefix(next))
                    .count();
                if run > MAX_NESTING {
                    return Err(too_deep(punct.span(), "operators in a row"));
                }
            }
            TokenTree::Punct(punct) if is_dot(&token) && (at < 3 || !is_dot(&level[at - 3])) => {
                // A chain `.a().b()…` at this level: dot, name, arguments, repeated.
                let mut chain = 0;
                let mut index = at;
                while index + 2 < level.len() + 1
                    && level.get(index).is_some_and(is_dot)
                    && matches!(level.get(index + 1), Some(TokenTree::Ident(_)))
                    && matches!(level.get(index + 2), Some(TokenTree::Group(group)) if group.delimiter() == Delimiter::Parenthesis)
                {
                    chain += 1;
                    index += 3;
                }
                if chain > MAX_NESTING {
                    return Err(too_deep(punct.span(), "method calls in a chain"));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

#[derive(Clone)]
struct RawDeclaration {
    attrs: Vec<Attribute>,
    name: Ident,
}

impl Parse for RawDeclaration {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        Ok(RawDeclaration {
            attrs: input.call(Attribute::parse_outer)?,
            name: input.parse()?,
        })
    }
}

/// `name: value` of `constraints` and `rolling`, with doc comments.
#[derive(Clone)]
struct RawConstraint {
    attrs: Vec<Attribute>,
    name: Ident,
    value: syn::Expr,
}

impl Parse for RawConstraint {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let name = input.parse()?;
        input.parse::<Token![:]>().map_err(|error| {
            syn::Error::new(
                error.span(),
                "a constraint is `name: expression`, the expression that must stay zero",
            )
        })?;
        Ok(RawConstraint {
            attrs,
            name,
            value: input.parse()?,
        })
    }
}

#[derive(Clone)]
struct RawForce {
    coordinate: Ident,
    value: syn::Expr,
}

impl Parse for RawForce {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let coordinate = input.parse()?;
        input.parse::<Token![:]>()?;
        Ok(RawForce {
            coordinate,
            value: input.parse()?,
        })
    }
}

#[derive(Clone)]
enum RawSection {
    Declarations {
        keyword: Ident,
        items: Vec<RawDeclaration>,
    },
    Definition {
        attrs: Vec<Attribute>,
        name: Ident,
        value: syn::Expr,
    },
    Energy {
        keyword: Ident,
        value: syn::Expr,
    },
    Forces {
        keyword: Ident,
        items: Vec<RawForce>,
    },
    OperatingPoint {
        keyword: Ident,
        items: Vec<syn::Expr>,
    },
    /// `nondimensional`, `groups` or `coefficients`: `name = value` entries.
    Analysis {
        keyword: Ident,
        items: Vec<RawAssignment>,
    },
    /// `independent { nu.dot() = rate }`.
    Independent {
        keyword: Ident,
        items: Vec<syn::Expr>,
    },
    /// `small_parameter = e;`.
    SmallParameter {
        keyword: Ident,
        value: syn::Expr,
    },
    /// `prescribed { u.dot() = … }`, `speeds { w = … }`, `first_order_in { q, … }`,
    /// `state { q, q.dot(), w, … }`.
    Formulation {
        keyword: Ident,
        items: Vec<syn::Expr>,
    },
    /// `period = 2 * pi / w;`: the period of a linearisation with periodic coefficients.
    Period {
        keyword: Ident,
        value: syn::Expr,
    },
    /// `constraints { name: Φ }` or `rolling { name: A q̇ + a }`.
    Constraints {
        keyword: Ident,
        items: Vec<RawConstraint>,
    },
}

/// `name = value`, with doc comments.
#[derive(Clone)]
struct RawAssignment {
    attrs: Vec<Attribute>,
    name: Ident,
    value: syn::Expr,
}

impl Parse for RawAssignment {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let name = input.parse()?;
        input.parse::<Token![=]>()?;
        Ok(RawAssignment {
            attrs,
            name,
            value: input.parse()?,
        })
    }
}

struct RawModel {
    attrs: Vec<Attribute>,
    name: Ident,
    sections: Vec<RawSection>,
}

/// A variant of a family, declared by `pub struct Name { sections }`: a model of its own.
struct RawVariant {
    attrs: Vec<Attribute>,
    name: Ident,
}

/// A section of a family, in source order: shared by every variant, or one variant's (from its
/// declaring block or a later `Name { … }`).
enum RawItem {
    Shared(RawSection),
    Own(usize, RawSection),
}

/// The body of one `model!`: a single model (`pub struct Name;` first, then its sections), or
/// a family of variants, each of which is every shared section and its own, in source order.
struct RawInvocation {
    /// The single model's doc and name.
    head: Option<(Vec<Attribute>, Ident)>,
    items: Vec<RawItem>,
    variants: Vec<RawVariant>,
}

fn braced<T: Parse>(input: ParseStream) -> syn::Result<Vec<T>> {
    let content;
    syn::braced!(content in input);
    Ok(Punctuated::<T, Token![,]>::parse_terminated(&content)?
        .into_iter()
        .collect())
}

/// Whether the input continues with `struct`, after a visibility if any.
fn peek_struct(input: ParseStream) -> bool {
    let fork = input.fork();
    fork.parse::<syn::Visibility>().is_ok() && fork.peek(Token![struct])
}

const STARTS_WITH_STRUCT: &str = "a model starts with `pub struct Name;`, the name of the generated type (or declares variants `pub struct Name { … }` that share its other sections)";

impl Parse for RawInvocation {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let start = input.span();
        let mut head = None;
        let mut items = Vec::new();
        let mut variants: Vec<RawVariant> = Vec::new();
        while !input.is_empty() {
            let attrs = input.call(Attribute::parse_outer)?;
            if let Some(index) = continued_variant(input, &variants)? {
                if let Some(attr) = attrs.first() {
                    return Err(syn::Error::new(
                        attr.span(),
                        "a variant's doc comment goes on its `pub struct`, not on a later block",
                    ));
                }
                input.parse::<Ident>()?;
                items.extend(
                    variant_block(input)?
                        .into_iter()
                        .map(|section| RawItem::Own(index, section)),
                );
                continue;
            }
            if !peek_struct(input) {
                if items.is_empty() && head.is_none() && !starts_section(input) {
                    return Err(syn::Error::new(input.span(), STARTS_WITH_STRUCT));
                }
                items.push(RawItem::Shared(parse_section(input, attrs)?));
                continue;
            }
            input.parse::<syn::Visibility>()?;
            input.parse::<Token![struct]>()?;
            let name: Ident = input.parse()?;
            if input.peek(Token![;]) {
                input.parse::<Token![;]>()?;
                if head.is_some() || !items.is_empty() || !variants.is_empty() {
                    return Err(syn::Error::new(
                        name.span(),
                        "`pub struct Name;` declares the one model of this `model!` and comes first; variants that share sections are `pub struct Name { … }`",
                    ));
                }
                head = Some((attrs, name));
            } else if input.peek(syn::token::Brace) {
                if head.is_some() {
                    return Err(syn::Error::new(
                        name.span(),
                        "a `model!` declares either one model, `pub struct Name;` and its sections, or variants `pub struct Name { … }` that share the sections outside them; not both",
                    ));
                }
                if variants.iter().any(|variant| variant.name == name) {
                    return Err(syn::Error::new(
                        name.span(),
                        format!("duplicate variant `{name}`; add sections to it later with `{name} {{ … }}`"),
                    ));
                }
                if variants.len() == MAX_VARIANTS {
                    return Err(syn::Error::new(
                        name.span(),
                        format!("a family has at most {MAX_VARIANTS} variants; declare the others in another `model!`"),
                    ));
                }
                let index = variants.len();
                items.extend(
                    variant_block(input)?
                        .into_iter()
                        .map(|section| RawItem::Own(index, section)),
                );
                variants.push(RawVariant { attrs, name });
            } else {
                return Err(syn::Error::new(
                    input.span(),
                    "expected `;` after the model's name, or `{ … }` with the sections of a variant",
                ));
            }
        }
        if head.is_none() && variants.is_empty() {
            return Err(syn::Error::new(start, STARTS_WITH_STRUCT));
        }
        Ok(RawInvocation {
            head,
            items,
            variants,
        })
    }
}

/// The index of the variant a `Name { … }` block continues, when the input is one: a name that
/// is no section keyword, before braces. A name declared by no variant above is an error there.
fn continued_variant(input: ParseStream, variants: &[RawVariant]) -> syn::Result<Option<usize>> {
    let fork = input.fork();
    let Ok(name) = fork.parse::<Ident>() else {
        return Ok(None);
    };
    if !fork.peek(syn::token::Brace) || SECTIONS.contains(&format!("`{name}`")) {
        return Ok(None);
    }
    match variants.iter().position(|variant| variant.name == name) {
        Some(index) => Ok(Some(index)),
        None => Err(syn::Error::new(
            name.span(),
            format!("unknown section `{name}`; expected one of {SECTIONS}, or a variant declared above as `pub struct {name} {{ … }}`"),
        )),
    }
}

/// The sections inside a variant's braces.
fn variant_block(input: ParseStream) -> syn::Result<Vec<RawSection>> {
    let content;
    syn::braced!(content in input);
    let mut sections = Vec::new();
    while !content.is_empty() {
        let attrs = content.call(Attribute::parse_outer)?;
        if peek_struct(&content) {
            return Err(syn::Error::new(
                content.span(),
                "variants do not nest: declare each `pub struct Name { … }` at the top of the `model!`",
            ));
        }
        sections.push(parse_section(&content, attrs)?);
    }
    Ok(sections)
}

/// Whether the input starts a section: `let` or a section keyword.
fn starts_section(input: ParseStream) -> bool {
    input.peek(Token![let])
        || input
            .fork()
            .parse::<Ident>()
            .is_ok_and(|keyword| SECTIONS.contains(&format!("`{keyword}`")))
}

/// One section, after its doc comments `attrs`.
fn parse_section(input: ParseStream, attrs: Vec<Attribute>) -> syn::Result<RawSection> {
    if input.peek(Token![let]) {
        input.parse::<Token![let]>()?;
        let name = input.parse()?;
        input.parse::<Token![=]>()?;
        let value = input.parse()?;
        input.parse::<Token![;]>()?;
        return Ok(RawSection::Definition { attrs, name, value });
    }
    let keyword: Ident = input.parse().map_err(|error| {
        syn::Error::new(
            error.span(),
            format!("expected a section: one of {SECTIONS}"),
        )
    })?;
    if let Some(attr) = attrs.first() {
        return Err(syn::Error::new(
            attr.span(),
            "doc comments go on `let` definitions and on declared names, not on sections",
        ));
    }
    let section = match keyword.to_string().as_str() {
        "coordinates" | "parameters" | "inputs" => RawSection::Declarations {
            items: braced(input)?,
            keyword,
        },
        "kinetic" | "potential" | "dissipation" => {
            input.parse::<Token![=]>()?;
            let value = input.parse()?;
            input.parse::<Token![;]>()?;
            RawSection::Energy { keyword, value }
        }
        "forces" => RawSection::Forces {
            items: braced(input)?,
            keyword,
        },
        "operating_point" => RawSection::OperatingPoint {
            items: braced(input)?,
            keyword,
        },
        "nondimensional" | "groups" | "coefficients" => RawSection::Analysis {
            items: braced(input)?,
            keyword,
        },
        "independent" => RawSection::Independent {
            items: braced(input)?,
            keyword,
        },
        "constraints" | "rolling" => RawSection::Constraints {
            items: braced(input)?,
            keyword,
        },
        "prescribed" | "speeds" | "first_order_in" | "state" | "dependent" => {
            RawSection::Formulation {
                items: braced(input)?,
                keyword,
            }
        }
        "power" => {
            input.parse::<Token![=]>()?;
            let value = input.parse()?;
            input.parse::<Token![;]>()?;
            RawSection::Energy { keyword, value }
        }
        "small_parameter" => {
            input.parse::<Token![=]>()?;
            let value = input.parse()?;
            input.parse::<Token![;]>()?;
            RawSection::SmallParameter { keyword, value }
        }
        "period" => {
            input.parse::<Token![=]>()?;
            let value = input.parse()?;
            input.parse::<Token![;]>()?;
            RawSection::Period { keyword, value }
        }
        other => {
            return Err(syn::Error::new(
                keyword.span(),
                format!("unknown section `{other}`; expected one of {SECTIONS}"),
            ));
        }
    };
    Ok(section)
}

/// The joined text of `///` comments.
fn doc_text(attrs: &[Attribute]) -> String {
    let mut lines = Vec::new();
    for attr in attrs {
        if let syn::Meta::NameValue(name_value) = &attr.meta {
            if name_value.path.is_ident("doc") {
                if let syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(text),
                    ..
                }) = &name_value.value
                {
                    let line = text.value();
                    lines.push(
                        line.strip_prefix(' ')
                            .unwrap_or(&line)
                            .trim_end()
                            .to_string(),
                    );
                }
            }
        }
    }
    lines.join("\n")
}

/// Collects errors, then reports them together (serde's `Ctxt`).
#[derive(Default)]
struct Ctxt {
    errors: Vec<syn::Error>,
}

impl Ctxt {
    fn error(&mut self, span: Span, message: impl Into<String>) {
        self.errors.push(syn::Error::new(span, message.into()));
    }

    /// An error over all of `tokens`: on stable Rust a macro cannot join spans, but
    /// `new_spanned` underlines from the first token to the last.
    fn error_spanned(&mut self, tokens: impl ToTokens, message: impl Into<String>) {
        self.errors
            .push(syn::Error::new_spanned(tokens, message.into()));
    }

    fn finish<T>(self, value: T) -> syn::Result<T> {
        let mut errors = self.errors.into_iter();
        match errors.next() {
            None => Ok(value),
            Some(mut first) => {
                for error in errors {
                    first.combine(error);
                }
                Err(first)
            }
        }
    }
}

/// Where an expression stands, which decides the symbols it may use.
#[derive(Clone, Copy, PartialEq)]
enum Place {
    Definition,
    Kinetic,
    Potential,
    Dissipation,
    Force,
    OperatingPoint,
    /// A scale of the nondimensional form, or the time rate (which alone may use `t`).
    Scale,
    Group,
    Coefficient,
    Holonomic,
    Rolling,
    Period,
}

impl Place {
    fn describe(self) -> &'static str {
        match self {
            Place::Definition => "a definition",
            Place::Kinetic => "the kinetic energy",
            Place::Potential => "the potential energy",
            Place::Dissipation => "the dissipation function",
            Place::Force => "a generalized force",
            Place::OperatingPoint => "an operating-point value",
            Place::Scale => "a nondimensional scale",
            Place::Group => "a group",
            Place::Coefficient => "a coefficient",
            Place::Holonomic => "a holonomic constraint",
            Place::Rolling => "a rolling constraint",
            Place::Period => "the period",
        }
    }
}

/// What a definition depends on, so that using it is checked like using its contents.
#[derive(Clone, Copy, Default)]
struct Dependencies {
    state: bool,
    rates: bool,
    inputs: bool,
    /// Inputs without a declared rate.
    unprescribed_inputs: bool,
    /// Unknowns of the operating point (`l = solve(l_eq)`).
    unknowns: bool,
}

struct Scope {
    names: BTreeMap<String, Symbol>,
    /// Vector and matrix definitions (`let rho = [p1, l + p2, p3];`): their components are
    /// scalar definitions.
    values: BTreeMap<String, Value>,
    /// Inputs with a declared rate (`prescribed { u.dot() = … }`), which the energies may use.
    prescribed: std::collections::BTreeSet<usize>,
    definition_dependencies: Vec<Dependencies>,
    /// `ν̇` of the independent variable, which `nu.dot()` stands for.
    independent_rate: Option<Expr>,
}

struct Lowering<'a> {
    scope: &'a Scope,
    ctxt: &'a mut Ctxt,
    place: Place,
    dependencies: Dependencies,
}

impl Lowering<'_> {
    /// A scalar expression.
    fn lower(&mut self, expr: &syn::Expr) -> Expr {
        let value = self.value(expr);
        self.scalar(value, expr)
    }

    fn scalar(&mut self, value: Value, expr: &syn::Expr) -> Expr {
        match value {
            Value::Scalar(scalar) => scalar,
            other => {
                self.ctxt.error_spanned(expr, format!("expected a scalar here, found a {}; take a component `v[0]` or `dot(a, b)`", other.kind()));
                Expr::zero()
            }
        }
    }

    /// A scalar, 3-vector or 3×3-matrix expression.
    fn value(&mut self, expr: &syn::Expr) -> Value {
        match expr {
            syn::Expr::Paren(inner) => self.value(&inner.expr),
            syn::Expr::Group(inner) => self.value(&inner.expr),
            syn::Expr::Path(path) => match path.path.get_ident().and_then(|ident| {
                self.scope
                    .values
                    .get(&ident.to_string())
                    .map(|value| (ident, value.clone()))
            }) {
                Some((ident, value)) => {
                    // Each component is a definition: check it like one.
                    for symbol in value.components().iter().flat_map(Expr::symbols) {
                        self.check_symbol(symbol, ident, &ident.to_string());
                    }
                    value
                }
                None => Value::Scalar(self.scalar_expression(expr)),
            },
            syn::Expr::Array(array) => self.array(array),
            syn::Expr::Index(index) => self.index(index),
            syn::Expr::Unary(syn::ExprUnary {
                op: syn::UnOp::Neg(_),
                expr: operand,
                ..
            }) => {
                let value = self.value(operand);
                value.map(&|component| -component)
            }
            syn::Expr::Binary(binary)
                if matches!(
                    binary.op,
                    syn::BinOp::Add(_)
                        | syn::BinOp::Sub(_)
                        | syn::BinOp::Mul(_)
                        | syn::BinOp::Div(_)
                ) =>
            {
                self.chain(expr, binary)
            }
            syn::Expr::Call(call) => match self.vector_function(call) {
                Some(value) => value,
                None => Value::Scalar(self.function_call(call)),
            },
            _ => Value::Scalar(self.scalar_expression(expr)),
        }
    }

    /// A chain `a + b - c …` or `a * b / c …` of one precedence level. syn builds it left-deep,
    /// one level per operator, so it is walked in a loop (a sum of many thousand terms must
    /// not recurse that deep), and all-scalar chains become one flat sum or product.
    fn chain(&mut self, expr: &syn::Expr, binary: &syn::ExprBinary) -> Value {
        let additive = |op: &syn::BinOp| matches!(op, syn::BinOp::Add(_) | syn::BinOp::Sub(_));
        let multiplicative =
            |op: &syn::BinOp| matches!(op, syn::BinOp::Mul(_) | syn::BinOp::Div(_));
        let is_additive = additive(&binary.op);
        let mut operands: Vec<(syn::BinOp, &syn::Expr)> = Vec::new();
        let mut leftmost = expr;
        while let syn::Expr::Binary(inner) = leftmost {
            if (is_additive && additive(&inner.op)) || (!is_additive && multiplicative(&inner.op)) {
                operands.push((inner.op, &inner.right));
                leftmost = &inner.left;
            } else {
                break;
            }
        }
        operands.reverse();
        let first = self.value(leftmost);
        let rest: Vec<(syn::BinOp, &syn::Expr, Value)> = operands
            .into_iter()
            .map(|(op, operand)| (op, operand, self.value(operand)))
            .collect();
        for (op, operand, value) in &rest {
            if matches!(op, syn::BinOp::Div(_))
                && matches!(value, Value::Scalar(divisor) if divisor.is_zero())
            {
                self.ctxt.error_spanned(operand, "division by zero");
                return Value::Scalar(Expr::zero());
            }
        }
        if matches!(first, Value::Scalar(_))
            && rest
                .iter()
                .all(|(_, _, value)| matches!(value, Value::Scalar(_)))
        {
            let scalar = |value: Value| match value {
                Value::Scalar(scalar) => scalar,
                _ => Expr::zero(),
            };
            let mut items = vec![scalar(first)];
            for (op, _, value) in rest {
                let value = scalar(value);
                items.push(match op {
                    syn::BinOp::Sub(_) => -value,
                    syn::BinOp::Div(_) => Expr::one() / value,
                    _ => value,
                });
            }
            return Value::Scalar(if is_additive {
                Expr::sum(items)
            } else {
                Expr::product(items)
            });
        }
        let mut value = first;
        for (op, _, right) in rest {
            value = match Value::binary(value, op, right) {
                Ok(value) => value,
                Err(message) => {
                    self.ctxt.error_spanned(expr, message);
                    return Value::Scalar(Expr::zero());
                }
            };
        }
        value
    }

    fn scalar_expression(&mut self, expr: &syn::Expr) -> Expr {
        match expr {
            syn::Expr::Lit(literal) => self.literal(literal),
            syn::Expr::Path(path) => match path.path.get_ident() {
                Some(ident) if path.qself.is_none() => self.identifier(ident),
                _ => self.unsupported(expr, "a path; use plain names declared in the model"),
            },
            syn::Expr::Unary(syn::ExprUnary {
                op: syn::UnOp::Neg(_),
                expr: operand,
                ..
            }) => -self.lower(operand),
            syn::Expr::Binary(binary) => {
                let left = self.lower(&binary.left);
                let right = self.lower(&binary.right);
                match binary.op {
                    syn::BinOp::Add(_) => left + right,
                    syn::BinOp::Sub(_) => left - right,
                    syn::BinOp::Mul(_) => left * right,
                    syn::BinOp::Div(_) => left / right,
                    syn::BinOp::BitXor(_) => {
                        self.ctxt.error(binary.op.span(), "`^` is exclusive or in Rust, not a power; write `x.powi(2)` or `x.powf(y)`");
                        Expr::zero()
                    }
                    other => {
                        self.ctxt.error(other.span(), format!("unsupported operator `{}`; expressions use `+ - * /` and powers `x.powi(n)`", other.to_token_stream()));
                        Expr::zero()
                    }
                }
            }
            syn::Expr::MethodCall(call) => self.method_call(call),
            syn::Expr::Call(call) => self.function_call(call),
            _ => self.unsupported(expr, "this expression"),
        }
    }

    fn unsupported(&mut self, expr: &syn::Expr, what: &str) -> Expr {
        self.ctxt
            .error_spanned(expr, format!("unsupported in a model expression: {what}"));
        Expr::zero()
    }

    fn literal(&mut self, literal: &syn::ExprLit) -> Expr {
        let parsed = match &literal.lit {
            syn::Lit::Int(int) if int.suffix().is_empty() => {
                Rational::parse_decimal(int.base10_digits())
            }
            syn::Lit::Float(float) if float.suffix().is_empty() => {
                Rational::parse_decimal(float.base10_digits())
            }
            syn::Lit::Int(_) | syn::Lit::Float(_) => {
                self.ctxt.error(
                    literal.span(),
                    "numbers in a model are exact and take no type suffix",
                );
                return Expr::zero();
            }
            _ => {
                self.ctxt.error(
                    literal.span(),
                    "only numeric literals can appear in a model expression",
                );
                return Expr::zero();
            }
        };
        match parsed {
            Some(value) => Expr::Number(value),
            None => {
                self.ctxt
                    .error(literal.span(), "number is too large to represent exactly");
                Expr::zero()
            }
        }
    }

    fn identifier(&mut self, ident: &Ident) -> Expr {
        let name = ident.to_string();
        let symbol = match name.as_str() {
            "t" => Symbol::Time,
            "pi" => Symbol::Pi,
            _ => match self.scope.names.get(&name) {
                Some(symbol) => *symbol,
                None => {
                    let hint = if RESERVED.contains(&name.as_str()) {
                        "; functions are called, e.g. `sin(x)` or `x.sin()`"
                    } else {
                        ""
                    };
                    self.ctxt.error(ident.span(), format!("unknown identifier `{name}`: declare it under `coordinates`, `parameters` or `inputs`, or define it with `let` before this use{hint}"));
                    return Expr::zero();
                }
            },
        };
        self.check_symbol(symbol, ident, &name);
        Expr::Symbol(symbol)
    }

    fn check_symbol(&mut self, symbol: Symbol, tokens: &dyn ToTokens, name: &str) {
        let dependencies = match symbol {
            Symbol::Coordinate(_) | Symbol::Time => Dependencies {
                state: true,
                ..Default::default()
            },
            Symbol::Rate(_) => Dependencies {
                state: true,
                rates: true,
                ..Default::default()
            },
            Symbol::Input(index) => Dependencies {
                inputs: true,
                unprescribed_inputs: !self.scope.prescribed.contains(&index),
                ..Default::default()
            },
            Symbol::Definition(index) => self.scope.definition_dependencies[index],
            Symbol::Unknown(_) => Dependencies {
                unknowns: true,
                ..Default::default()
            },
            Symbol::Parameter(_)
            | Symbol::Pi
            | Symbol::Group(_)
            | Symbol::Coefficient(_)
            | Symbol::Entry(..) => Dependencies::default(),
            Symbol::Independent => Dependencies {
                state: true,
                ..Default::default()
            },
        };
        let place = self.place.describe();
        let unprescribed = match symbol {
            Symbol::Input(index) => !self.scope.prescribed.contains(&index),
            Symbol::Definition(_) => dependencies.unprescribed_inputs,
            _ => false,
        };
        if unprescribed
            && matches!(
                self.place,
                Place::Kinetic | Place::Potential | Place::Dissipation
            )
        {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("{place} cannot depend on inputs (`{name}`); inputs enter through `forces`, or declare the input's rate under `prescribed`"));
        }
        if dependencies.inputs && matches!(self.place, Place::Holonomic | Place::Rolling) {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("{place} cannot depend on inputs (`{name}`); it may depend on the coordinates, parameters and `t`"));
        }
        if dependencies.rates && self.place == Place::Holonomic {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("a holonomic constraint depends on the coordinates and `t` only (`{name}`); a constraint linear in the rates belongs in `rolling`"));
        }
        if dependencies.rates && self.place == Place::Potential {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("the potential energy cannot depend on rates (`{name}`); put velocity-dependent terms in `kinetic` or `forces`"));
        }
        if dependencies.state
            && matches!(
                self.place,
                Place::OperatingPoint
                    | Place::Scale
                    | Place::Group
                    | Place::Coefficient
                    | Place::Period
            )
            && !(self.place == Place::Scale && matches!(symbol, Symbol::Time | Symbol::Independent))
        {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("{place} must be a constant: it cannot depend on coordinates, rates or time (`{name}`)"));
        }
        let constant = matches!(
            self.place,
            Place::OperatingPoint
                | Place::Scale
                | Place::Group
                | Place::Coefficient
                | Place::Period
        );
        if dependencies.inputs && constant {
            self.ctxt.error_spanned(
                tokens.to_token_stream(),
                format!("{place} must be a constant: it cannot depend on inputs (`{name}`)"),
            );
        }
        if dependencies.unknowns
            && !matches!(
                self.place,
                Place::Definition | Place::Scale | Place::Group | Place::Coefficient
            )
        {
            self.ctxt.error_spanned(tokens.to_token_stream(), format!("{place} cannot use the operating point's unknown (`{name}`): it is solved from the equations of motion, so only the analysis sections (`nondimensional`, `groups`, `coefficients`) may use it"));
        }
        self.dependencies.state |= dependencies.state;
        self.dependencies.unknowns |= dependencies.unknowns;
        self.dependencies.rates |= dependencies.rates;
        self.dependencies.inputs |= dependencies.inputs;
        self.dependencies.unprescribed_inputs |= dependencies.unprescribed_inputs;
    }

    fn method_call(&mut self, call: &syn::ExprMethodCall) -> Expr {
        let method = call.method.to_string();
        let arguments: Vec<&syn::Expr> = call.args.iter().collect();
        let arity = |this: &mut Self, expected: usize| {
            if arguments.len() != expected {
                this.ctxt.error(
                    call.method.span(),
                    format!(
                        "`.{method}()` takes {expected} argument{}",
                        if expected == 1 { "" } else { "s" }
                    ),
                );
                false
            } else {
                true
            }
        };
        match method.as_str() {
            "dot" => {
                if !arity(self, 0) {
                    return Expr::zero();
                }
                self.rate(call)
            }
            "ddot" => {
                self.acceleration(call.method.span());
                Expr::zero()
            }
            "sqrt" => {
                let receiver = self.lower(&call.receiver);
                if arity(self, 0) {
                    receiver.sqrt()
                } else {
                    Expr::zero()
                }
            }
            "powi" | "powf" | "pow" => {
                let receiver = self.lower(&call.receiver);
                if !arity(self, 1) {
                    return Expr::zero();
                }
                let exponent = self.lower(arguments[0]);
                self.power(receiver, exponent, call.method.span())
            }
            name => match Function::ALL
                .iter()
                .find(|function| function.name() == name)
            {
                Some(function) => {
                    let receiver = self.lower(&call.receiver);
                    if arity(self, 0) {
                        receiver.call(*function)
                    } else {
                        Expr::zero()
                    }
                }
                None => {
                    self.ctxt
                        .error(call.method.span(), unsupported_function(name));
                    Expr::zero()
                }
            },
        }
    }

    /// `base ^ exponent`, with zero to a negative power an error (it is a division by zero).
    fn power(&mut self, base: Expr, exponent: Expr, span: Span) -> Expr {
        if base.is_zero() && matches!(&exponent, Expr::Number(value) if value.numerator() < 0) {
            self.ctxt
                .error(span, "division by zero: zero to a negative power");
            return Expr::zero();
        }
        base.pow(exponent)
    }

    fn rate(&mut self, call: &syn::ExprMethodCall) -> Expr {
        let receiver = match &*call.receiver {
            syn::Expr::Path(path) => path.path.get_ident().cloned(),
            syn::Expr::MethodCall(inner) if inner.method == "dot" => {
                self.acceleration(call.method.span());
                return Expr::zero();
            }
            _ => None,
        };
        let Some(ident) = receiver else {
            self.ctxt.error(
                call.receiver.span(),
                "`.dot()` applies to a generalized coordinate, e.g. `theta.dot()`",
            );
            return Expr::zero();
        };
        match self.scope.names.get(&ident.to_string()) {
            Some(Symbol::Coordinate(index)) => {
                let symbol = Symbol::Rate(*index);
                self.check_symbol(symbol, call, &format!("{ident}.dot()"));
                Expr::Symbol(symbol)
            }
            Some(Symbol::Independent) => match &self.scope.independent_rate {
                Some(rate) => {
                    self.check_symbol(Symbol::Independent, call, &format!("{ident}.dot()"));
                    rate.clone()
                }
                None => Expr::zero(),
            },
            Some(_) => {
                self.ctxt.error(
                    ident.span(),
                    format!(
                        "`{ident}` is not a generalized coordinate, so it has no rate `.dot()`"
                    ),
                );
                Expr::zero()
            }
            None if RESERVED.contains(&ident.to_string().as_str()) => {
                self.ctxt.error(
                    ident.span(),
                    format!(
                        "`{ident}` is not a generalized coordinate, so it has no rate `.dot()`"
                    ),
                );
                Expr::zero()
            }
            None => self.identifier(&ident),
        }
    }

    fn acceleration(&mut self, span: Span) {
        let place = self.place.describe();
        self.ctxt.error(span, format!("accelerations cannot appear in {place}: the equations of motion supply them; use coordinates and rates `q.dot()` only"));
    }

    fn function_call(&mut self, call: &syn::ExprCall) -> Expr {
        let name = match &*call.func {
            syn::Expr::Path(path) => path.path.get_ident().map(|ident| ident.to_string()),
            _ => None,
        };
        let Some(name) = name else {
            return self.unsupported(
                &call.func,
                "a call of something other than a named function",
            );
        };
        if let Some(matrix) = [Matrix::Mass, Matrix::Damping, Matrix::Stiffness]
            .into_iter()
            .find(|matrix| matrix.name() == name)
        {
            return self.entry(call, matrix);
        }
        let arguments: Vec<Expr> = call
            .args
            .iter()
            .map(|argument| self.lower(argument))
            .collect();
        let expected = if name == "pow" { 2 } else { 1 };
        let known = name == "pow"
            || name == "sqrt"
            || Function::ALL.iter().any(|function| function.name() == name);
        if !known {
            self.ctxt
                .error(call.func.span(), unsupported_function(&name));
            return Expr::zero();
        }
        if arguments.len() != expected {
            self.ctxt.error(
                call.func.span(),
                format!(
                    "`{name}` takes {expected} argument{}",
                    if expected == 1 { "" } else { "s" }
                ),
            );
            return Expr::zero();
        }
        let mut arguments = arguments.into_iter();
        let first = arguments.next().unwrap_or_else(Expr::zero);
        match name.as_str() {
            "pow" => {
                let exponent = arguments.next().unwrap_or_else(Expr::zero);
                self.power(first, exponent, call.func.span())
            }
            "sqrt" => first.sqrt(),
            _ => match Function::ALL
                .iter()
                .find(|function| function.name() == name)
            {
                Some(function) => first.call(*function),
                None => Expr::zero(),
            },
        }
    }
}

impl Lowering<'_> {
    /// `mass(row, column)`, `damping(…)`, `stiffness(…)`: an entry of the linear equations.
    fn entry(&mut self, call: &syn::ExprCall, matrix: Matrix) -> Expr {
        let name = matrix.name();
        if self.place != Place::Coefficient {
            self.ctxt.error(call.func.span(), format!("`{name}(row, column)` names an entry of the linear equations; it can appear only under `coefficients`"));
            return Expr::zero();
        }
        let mut indices = Vec::new();
        for argument in &call.args {
            let coordinate = match argument {
                syn::Expr::Path(path) => path.path.get_ident().and_then(|ident| {
                    match self.scope.names.get(&ident.to_string()) {
                        Some(Symbol::Coordinate(index)) => Some(*index),
                        _ => None,
                    }
                }),
                _ => None,
            };
            match coordinate {
                Some(index) => indices.push(index),
                None => self.ctxt.error_spanned(argument, format!("`{name}(row, column)` takes two generalized coordinates: the equation (row) and the coordinate (column)")),
            }
        }
        if call.args.len() != 2 {
            self.ctxt.error(
                call.func.span(),
                format!("`{name}` takes 2 arguments, the row and the column coordinates"),
            );
            return Expr::zero();
        }
        match indices[..] {
            [row, column] => Expr::Symbol(Symbol::Entry(matrix, row, column)),
            _ => Expr::zero(),
        }
    }
}

/// A value of the model language's 3-D kinematics: a scalar, a 3-vector or a 3×3 matrix (rows).
#[derive(Clone, Debug)]
// Values live only while one expression is lowered; boxing the matrix would buy nothing.
#[allow(clippy::large_enum_variant)]
enum Value {
    Scalar(Expr),
    Vector([Expr; 3]),
    Matrix([[Expr; 3]; 3]),
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "scalar",
            Value::Vector(_) => "3-vector",
            Value::Matrix(_) => "3×3 matrix",
        }
    }

    fn components(&self) -> Vec<Expr> {
        match self {
            Value::Scalar(scalar) => vec![scalar.clone()],
            Value::Vector(vector) => vector.to_vec(),
            Value::Matrix(matrix) => matrix.iter().flatten().cloned().collect(),
        }
    }

    fn map(self, function: &dyn Fn(Expr) -> Expr) -> Value {
        match self {
            Value::Scalar(scalar) => Value::Scalar(function(scalar)),
            Value::Vector(vector) => Value::Vector(vector.map(function)),
            Value::Matrix(matrix) => Value::Matrix(matrix.map(|row| row.map(function))),
        }
    }

    fn binary(left: Value, op: syn::BinOp, right: Value) -> Result<Value, String> {
        use crate::space;
        let (left_kind, right_kind) = (left.kind(), right.kind());
        let mismatch =
            |symbol: &str| format!("cannot apply `{symbol}` to a {left_kind} and a {right_kind}");
        Ok(match (op, left, right) {
            (syn::BinOp::Add(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a + b),
            (syn::BinOp::Sub(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a - b),
            (syn::BinOp::Mul(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a * b),
            (syn::BinOp::Div(_), Value::Scalar(a), Value::Scalar(b)) => Value::Scalar(a / b),
            (syn::BinOp::Add(_), Value::Vector(a), Value::Vector(b)) => {
                Value::Vector(space::add(&a, &b))
            }
            (syn::BinOp::Sub(_), Value::Vector(a), Value::Vector(b)) => {
                Value::Vector(space::sub(&a, &b))
            }
            (syn::BinOp::Add(_), Value::Matrix(a), Value::Matrix(b)) => {
                Value::Matrix([0, 1, 2].map(|i| space::add(&a[i], &b[i])))
            }
            (syn::BinOp::Sub(_), Value::Matrix(a), Value::Matrix(b)) => {
                Value::Matrix([0, 1, 2].map(|i| space::sub(&a[i], &b[i])))
            }
            (syn::BinOp::Mul(_), Value::Scalar(a), value)
            | (syn::BinOp::Mul(_), value, Value::Scalar(a)) => {
                value.map(&|component| a.clone() * component)
            }
            (syn::BinOp::Div(_), value, Value::Scalar(a)) => {
                value.map(&|component| component / a.clone())
            }
            (syn::BinOp::Mul(_), Value::Matrix(a), Value::Vector(b)) => {
                Value::Vector(space::apply(&a, &b))
            }
            (syn::BinOp::Mul(_), Value::Matrix(a), Value::Matrix(b)) => {
                Value::Matrix(space::multiply(&a, &b))
            }
            (syn::BinOp::Mul(_), Value::Vector(_), Value::Vector(_)) => {
                return Err(
                    "`*` of two vectors is ambiguous; write `dot(a, b)` or `cross(a, b)`".into(),
                )
            }
            (syn::BinOp::Add(_), ..) => return Err(mismatch("+")),
            (syn::BinOp::Sub(_), ..) => return Err(mismatch("-")),
            (syn::BinOp::Mul(_), ..) => return Err(mismatch("*")),
            _ => return Err(mismatch("/")),
        })
    }
}

/// The functions of the 3-D kinematics, with their arities.
const VECTOR_FUNCTIONS: [(&str, usize, &str); 12] = [
    ("small_rotation", 3, "small_rotation(a, b, c): the direction cosines 1 + [θ×] of a small rotation, first order in the angles"),
    ("dot", 2, "dot(a, b): the scalar product of two vectors"),
    ("cross", 2, "cross(a, b): the vector product"),
    ("transpose", 1, "transpose(m)"),
    ("diag", 3, "diag(a, b, c): a diagonal matrix, e.g. an inertia tensor on principal axes"),
    ("rotation_123", 3, "rotation_123(q1, q2, q3): the direction cosines C_ij = reference_i · body_j of body-fixed 1-2-3 angles"),
    ("rotation_321", 3, "rotation_321(q1, q2, q3): the same for body-fixed 3-2-1 angles"),
    ("angular_velocity_123", 3, "angular_velocity_123(q1, q2, q3): the angular velocity on the body's axes from three coordinates' rates, body-fixed 1-2-3"),
    ("angular_velocity_321", 3, "angular_velocity_321(q1, q2, q3): the same for body-fixed 3-2-1 angles"),
    ("tidal_force", 5, "tidal_force(gm, radius, vertical, offset, mass): the central-gravity force less its value at the system's mass centre, first order in offset/radius"),
    ("gravity_torque", 5, "gravity_torque(gm, radius, vertical, offset, inertia): the central-gravity torque about the body's mass centre, first order in offset/radius"),
    ("gravity_potential", 6, "gravity_potential(gm, radius, vertical, offset, mass, inertia): the central-gravity potential to the same order"),
];

impl Lowering<'_> {
    fn array(&mut self, array: &syn::ExprArray) -> Value {
        let elements: Vec<Value> = array
            .elems
            .iter()
            .map(|element| self.value(element))
            .collect();
        if elements.len() != 3 {
            self.ctxt.error_spanned(
                array,
                "a vector has three components `[x, y, z]`, a matrix three rows",
            );
            return Value::Scalar(Expr::zero());
        }
        let scalars: Vec<Expr> = elements
            .iter()
            .filter_map(|value| {
                if let Value::Scalar(scalar) = value {
                    Some(scalar.clone())
                } else {
                    None
                }
            })
            .collect();
        let rows: Vec<[Expr; 3]> = elements
            .iter()
            .filter_map(|value| {
                if let Value::Vector(row) = value {
                    Some(row.clone())
                } else {
                    None
                }
            })
            .collect();
        match (scalars.len(), rows.len()) {
            (3, _) => Value::Vector([scalars[0].clone(), scalars[1].clone(), scalars[2].clone()]),
            (_, 3) => Value::Matrix([rows[0].clone(), rows[1].clone(), rows[2].clone()]),
            _ => {
                self.ctxt.error_spanned(array, "the components of `[…]` must be all scalars (a vector) or all vectors (the rows of a matrix)");
                Value::Scalar(Expr::zero())
            }
        }
    }

    fn index(&mut self, index: &syn::ExprIndex) -> Value {
        let value = self.value(&index.expr);
        let position = match &*index.index {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Int(int),
                ..
            }) => int
                .base10_parse::<usize>()
                .ok()
                .filter(|position| *position < 3),
            _ => None,
        };
        let Some(position) = position else {
            self.ctxt
                .error_spanned(&index.index, "an index is a literal 0, 1 or 2");
            return Value::Scalar(Expr::zero());
        };
        match value {
            Value::Vector(vector) => Value::Scalar(vector[position].clone()),
            Value::Matrix(matrix) => Value::Vector(matrix[position].clone()),
            Value::Scalar(_) => {
                self.ctxt
                    .error_spanned(&index.expr, "only a vector or a matrix can be indexed");
                Value::Scalar(Expr::zero())
            }
        }
    }

    /// The coordinate a kinematics function's angle argument names, or an error.
    fn angle_coordinate(&mut self, argument: &syn::Expr, function: &str) -> Option<usize> {
        let coordinate = match argument {
            syn::Expr::Path(path) => path.path.get_ident().and_then(|ident| {
                match self.scope.names.get(&ident.to_string()) {
                    Some(Symbol::Coordinate(index)) => Some(*index),
                    _ => None,
                }
            }),
            _ => None,
        };
        if coordinate.is_none() {
            self.ctxt.error_spanned(
                argument,
                format!("`{function}` takes generalized coordinates, whose rates it uses"),
            );
        }
        coordinate
    }

    /// A call of one of [`VECTOR_FUNCTIONS`], or `None` for a scalar function.
    fn vector_function(&mut self, call: &syn::ExprCall) -> Option<Value> {
        use crate::space;
        let name = match &*call.func {
            syn::Expr::Path(path) => path.path.get_ident()?.to_string(),
            _ => return None,
        };
        let (_, arity, usage) = VECTOR_FUNCTIONS
            .iter()
            .find(|(candidate, ..)| *candidate == name)?;
        let arguments: Vec<&syn::Expr> = call.args.iter().collect();
        if arguments.len() != *arity {
            self.ctxt.error(
                call.func.span(),
                format!("`{name}` takes {arity} arguments: {usage}"),
            );
            return Some(Value::Scalar(Expr::zero()));
        }
        if name.starts_with("angular_velocity") || name.starts_with("rotation") {
            let sequence = if name.ends_with("123") {
                space::XYZ
            } else {
                space::ZYX
            };
            let coordinates: Vec<usize> = arguments
                .iter()
                .filter_map(|argument| self.angle_coordinate(argument, &name))
                .collect();
            if coordinates.len() != 3 {
                return Some(Value::Scalar(Expr::zero()));
            }
            let angles = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Coordinate(coordinates[i])));
            for (argument, &index) in arguments.iter().zip(&coordinates) {
                self.check_symbol(
                    Symbol::Coordinate(index),
                    argument,
                    &argument.to_token_stream().to_string(),
                );
            }
            if name.starts_with("rotation") {
                return Some(Value::Matrix(space::body_fixed(sequence, &angles)));
            }
            for (argument, &index) in arguments.iter().zip(&coordinates) {
                self.check_symbol(
                    Symbol::Rate(index),
                    argument,
                    &format!("{}.dot()", argument.to_token_stream()),
                );
            }
            let rates = [0, 1, 2].map(|i| Expr::Symbol(Symbol::Rate(coordinates[i])));
            return Some(Value::Vector(space::angular_velocity(
                sequence, &angles, &rates,
            )));
        }
        let values: Vec<Value> = arguments
            .iter()
            .map(|argument| self.value(argument))
            .collect();
        let mut scalars = Vec::new();
        let mut vectors = Vec::new();
        let mut matrices = Vec::new();
        for value in &values {
            match value {
                Value::Scalar(scalar) => scalars.push(scalar.clone()),
                Value::Vector(vector) => vectors.push(vector.clone()),
                Value::Matrix(matrix) => matrices.push(matrix.clone()),
            }
        }
        let kinds: Vec<&str> = values.iter().map(Value::kind).collect();
        let expected: &[&str] = match name.as_str() {
            "dot" | "cross" => &["3-vector", "3-vector"],
            "transpose" => &["3×3 matrix"],
            "small_rotation" => &["scalar", "scalar", "scalar"],
            "diag" => &["scalar", "scalar", "scalar"],
            "tidal_force" => &["scalar", "scalar", "3-vector", "3-vector", "scalar"],
            "gravity_torque" => &["scalar", "scalar", "3-vector", "3-vector", "3×3 matrix"],
            _ => &[
                "scalar",
                "scalar",
                "3-vector",
                "3-vector",
                "scalar",
                "3×3 matrix",
            ],
        };
        if kinds != expected {
            self.ctxt.error_spanned(
                call,
                format!(
                    "`{name}` takes ({}), given ({}): {usage}",
                    expected.join(", "),
                    kinds.join(", ")
                ),
            );
            return Some(Value::Scalar(Expr::zero()));
        }
        Some(match name.as_str() {
            "dot" => Value::Scalar(space::dot(&vectors[0], &vectors[1])),
            "cross" => Value::Vector(space::cross(&vectors[0], &vectors[1])),
            "transpose" => Value::Matrix(space::transpose(&matrices[0])),
            "diag" => Value::Matrix(space::diagonal([
                scalars[0].clone(),
                scalars[1].clone(),
                scalars[2].clone(),
            ])),
            "small_rotation" => Value::Matrix(space::small_rotation(&[
                scalars[0].clone(),
                scalars[1].clone(),
                scalars[2].clone(),
            ])),
            "tidal_force" => Value::Vector(
                space::central_gravity_force(
                    &scalars[0],
                    &scalars[1],
                    &vectors[0],
                    &vectors[1],
                    &scalars[2],
                )
                .1,
            ),
            "gravity_torque" => Value::Vector(space::central_gravity_torque(
                &scalars[0],
                &scalars[1],
                &vectors[0],
                &vectors[1],
                &matrices[0],
            )),
            _ => Value::Scalar(space::central_gravity_potential(
                &scalars[0],
                &scalars[1],
                &vectors[0],
                &vectors[1],
                &scalars[2],
                &matrices[0],
            )),
        })
    }
}

fn unsupported_function(name: &str) -> String {
    format!("unsupported function `{name}`; the model language has sin, cos, tan, exp, ln, sqrt, powers `x.powi(n)`, `x.powf(y)`, `pow(x, y)`, and for 3-D kinematics dot, cross, transpose, diag, small_rotation, rotation_123, rotation_321, angular_velocity_123, angular_velocity_321, tidal_force, gravity_torque, gravity_potential")
}

fn lower(raw: RawModel) -> syn::Result<Model> {
    let mut ctxt = Ctxt::default();
    let mut scope = Scope {
        names: BTreeMap::new(),
        values: BTreeMap::new(),
        prescribed: Default::default(),
        definition_dependencies: Vec::new(),
        independent_rate: None,
    };
    let mut first_use: BTreeMap<String, &'static str> = BTreeMap::new();
    let mut declare = |ctxt: &mut Ctxt,
                       scope: &mut Scope,
                       ident: &Ident,
                       kind: &'static str,
                       symbol: Symbol| {
        let name = ident.to_string();
        if RESERVED.contains(&name.as_str()) {
            ctxt.error(ident.span(), format!("`{name}` is reserved in model expressions (time, pi and the functions); choose another name"));
        } else if let Some(previous) = first_use.get(&name) {
            ctxt.error(
                ident.span(),
                format!("duplicate name `{name}`: already declared as {previous}"),
            );
        } else {
            first_use.insert(name.clone(), kind);
            scope.names.insert(name, symbol);
        }
    };

    // Declarations first, wherever they stand, so that sections can come in any order.
    let mut coordinates = Vec::new();
    let mut parameters = Vec::new();
    let mut inputs = Vec::new();
    let mut seen_sections: BTreeMap<String, Span> = BTreeMap::new();
    for section in &raw.sections {
        let keyword = match section {
            RawSection::Declarations { keyword, .. }
            | RawSection::Energy { keyword, .. }
            | RawSection::Forces { keyword, .. }
            | RawSection::OperatingPoint { keyword, .. }
            | RawSection::Analysis { keyword, .. }
            | RawSection::Independent { keyword, .. }
            | RawSection::SmallParameter { keyword, .. }
            | RawSection::Formulation { keyword, .. }
            | RawSection::Period { keyword, .. }
            | RawSection::Constraints { keyword, .. } => keyword,
            RawSection::Definition { .. } => continue,
        };
        if seen_sections
            .insert(keyword.to_string(), keyword.span())
            .is_some()
        {
            ctxt.error(
                keyword.span(),
                format!("duplicate section `{keyword}`; a model has one of each"),
            );
        }
    }
    for section in &raw.sections {
        if let RawSection::Declarations { keyword, items } = section {
            for item in items {
                let declaration = Declaration {
                    name: item.name.to_string(),
                    docs: doc_text(&item.attrs),
                };
                match keyword.to_string().as_str() {
                    "coordinates" => {
                        declare(
                            &mut ctxt,
                            &mut scope,
                            &item.name,
                            "a coordinate",
                            Symbol::Coordinate(coordinates.len()),
                        );
                        coordinates.push(declaration);
                    }
                    "parameters" => {
                        declare(
                            &mut ctxt,
                            &mut scope,
                            &item.name,
                            "a parameter",
                            Symbol::Parameter(parameters.len()),
                        );
                        parameters.push(declaration);
                    }
                    _ => {
                        declare(
                            &mut ctxt,
                            &mut scope,
                            &item.name,
                            "an input",
                            Symbol::Input(inputs.len()),
                        );
                        inputs.push(declaration);
                    }
                }
            }
        }
    }
    if coordinates.is_empty() {
        ctxt.error(
            raw.name.span(),
            format!(
                "model `{}` declares no generalized coordinates; add `coordinates {{ q }}`",
                raw.name
            ),
        );
    }
    // The independent variable's name is declared with the others; its rate is read below.
    let mut independent_rate: Option<(&Ident, Ident, &syn::Expr)> = None;
    for section in &raw.sections {
        if let RawSection::Independent { keyword, items } = section {
            let malformed = "`independent` holds one entry, `nu.dot() = rate`: the independent variable and its rate as a function of it";
            let entry = match &items[..] {
                [syn::Expr::Assign(assign)] => match &*assign.left {
                    syn::Expr::MethodCall(call) if call.method == "dot" && call.args.is_empty() => {
                        match &*call.receiver {
                            syn::Expr::Path(path) => path
                                .path
                                .get_ident()
                                .cloned()
                                .map(|name| (name, &*assign.right)),
                            _ => None,
                        }
                    }
                    _ => None,
                },
                _ => None,
            };
            match entry {
                Some((name, rate)) => {
                    declare(
                        &mut ctxt,
                        &mut scope,
                        &name,
                        "the independent variable",
                        Symbol::Independent,
                    );
                    let mut lowering = Lowering {
                        scope: &scope,
                        ctxt: &mut ctxt,
                        place: Place::Definition,
                        dependencies: Dependencies::default(),
                    };
                    let value = lowering.lower(rate);
                    scope.independent_rate = Some(value);
                    independent_rate = Some((keyword, name, rate));
                }
                None => ctxt.error(keyword.span(), malformed),
            }
        }
    }

    // Prescribed inputs first too: whether the energies may use an input depends on it.
    let mut input_rates: Vec<Option<Expr>> = vec![None; inputs.len()];
    for section in &raw.sections {
        if let RawSection::Formulation { keyword, items } = section {
            if keyword != "prescribed" {
                continue;
            }
            for item in items {
                let target = match item {
                    syn::Expr::Assign(assign) => match &*assign.left {
                        syn::Expr::MethodCall(call)
                            if call.method == "dot" && call.args.is_empty() =>
                        {
                            match &*call.receiver {
                                syn::Expr::Path(path) => path.path.get_ident().and_then(|ident| {
                                    match scope.names.get(&ident.to_string()) {
                                        Some(Symbol::Input(index)) => {
                                            Some((*index, &*assign.right))
                                        }
                                        _ => None,
                                    }
                                }),
                                _ => None,
                            }
                        }
                        _ => None,
                    },
                    _ => None,
                };
                let Some((index, rate)) = target else {
                    ctxt.error_spanned(item, "a `prescribed` entry is `u.dot() = rate`, the rate of an input in parameters and inputs");
                    continue;
                };
                let mut lowering = Lowering {
                    scope: &scope,
                    ctxt: &mut ctxt,
                    place: Place::Definition,
                    dependencies: Dependencies::default(),
                };
                let value = lowering.lower(rate);
                if lowering.dependencies.state {
                    ctxt.error_spanned(
                        rate,
                        "an input's rate may depend only on parameters and inputs",
                    );
                }
                if input_rates[index].replace(value).is_some() {
                    ctxt.error_spanned(item, "this input's rate is given twice");
                }
                scope.prescribed.insert(index);
            }
        }
    }
    let mut without_operating_point = false;

    let mut definitions = Vec::new();
    let mut energies: BTreeMap<String, Expr> = BTreeMap::new();
    let mut forces = vec![Expr::zero(); coordinates.len()];
    let mut small_parameter = None;
    let mut period = None;
    let mut operating_point = OperatingPoint {
        coordinates: vec![Expr::zero(); coordinates.len()],
        rates: vec![Expr::zero(); coordinates.len()],
        inputs: vec![Expr::zero(); inputs.len()],
        unknowns: Vec::new(),
    };
    for section in &raw.sections {
        match section {
            RawSection::Declarations { .. } => {}
            RawSection::Definition { attrs, name, value } => {
                let mut lowering = Lowering {
                    scope: &scope,
                    ctxt: &mut ctxt,
                    place: Place::Definition,
                    dependencies: Dependencies::default(),
                };
                let value = lowering.value(value);
                let dependencies = lowering.dependencies;
                match value {
                    Value::Scalar(value) => {
                        declare(
                            &mut ctxt,
                            &mut scope,
                            name,
                            "a definition",
                            Symbol::Definition(definitions.len()),
                        );
                        scope.definition_dependencies.push(dependencies);
                        definitions.push(Definition {
                            name: name.to_string(),
                            docs: doc_text(attrs),
                            value,
                        });
                    }
                    vector_or_matrix => {
                        // One scalar definition per component, named `rho[0]` or `c[0][1]`.
                        let suffixes: Vec<String> = match &vector_or_matrix {
                            Value::Vector(_) => (0..3).map(|i| format!("[{i}]")).collect(),
                            _ => (0..3)
                                .flat_map(|i| (0..3).map(move |j| format!("[{i}][{j}]")))
                                .collect(),
                        };
                        let mut symbols = Vec::new();
                        for (suffix, component) in
                            suffixes.iter().zip(vector_or_matrix.components())
                        {
                            symbols.push(Expr::Symbol(Symbol::Definition(definitions.len())));
                            scope.definition_dependencies.push(dependencies);
                            definitions.push(Definition {
                                name: format!("{name}{suffix}"),
                                docs: doc_text(attrs),
                                value: component,
                            });
                        }
                        let value = match vector_or_matrix {
                            Value::Vector(_) => Value::Vector([
                                symbols[0].clone(),
                                symbols[1].clone(),
                                symbols[2].clone(),
                            ]),
                            _ => Value::Matrix([0, 1, 2].map(|i| {
                                [
                                    symbols[3 * i].clone(),
                                    symbols[3 * i + 1].clone(),
                                    symbols[3 * i + 2].clone(),
                                ]
                            })),
                        };
                        if RESERVED.contains(&name.to_string().as_str())
                            || scope.names.contains_key(&name.to_string())
                            || scope.values.contains_key(&name.to_string())
                        {
                            ctxt.error(name.span(), format!("duplicate or reserved name `{name}`"));
                        }
                        scope.values.insert(name.to_string(), value);
                    }
                }
            }
            RawSection::Energy { keyword, value } => {
                let place = match keyword.to_string().as_str() {
                    "kinetic" => Place::Kinetic,
                    "potential" => Place::Potential,
                    "power" => Place::Force,
                    _ => Place::Dissipation,
                };
                let mut lowering = Lowering {
                    scope: &scope,
                    ctxt: &mut ctxt,
                    place,
                    dependencies: Dependencies::default(),
                };
                let value = lowering.lower(value);
                energies.insert(keyword.to_string(), value);
            }
            RawSection::Forces { items, .. } => {
                let mut assigned = vec![false; coordinates.len()];
                for item in items {
                    let mut lowering = Lowering {
                        scope: &scope,
                        ctxt: &mut ctxt,
                        place: Place::Force,
                        dependencies: Dependencies::default(),
                    };
                    let value = lowering.lower(&item.value);
                    match scope.names.get(&item.coordinate.to_string()) {
                        Some(Symbol::Coordinate(index)) if assigned[*index] => {
                            ctxt.error(item.coordinate.span(), format!("duplicate force on `{}`", item.coordinate));
                        }
                        Some(Symbol::Coordinate(index)) => {
                            assigned[*index] = true;
                            forces[*index] = value;
                        }
                        _ => ctxt.error(item.coordinate.span(), format!("`{}` is not a generalized coordinate; `forces` maps coordinates to their generalized forces", item.coordinate)),
                    }
                }
            }
            RawSection::OperatingPoint { items, .. } if matches!(&items[..], [syn::Expr::Path(path)] if path.path.is_ident("none")) =>
            {
                without_operating_point = true;
            }
            RawSection::OperatingPoint { items, .. } => {
                for (ident, coordinate) in
                    lower_operating_point(items, &scope, &mut ctxt, &mut operating_point)
                {
                    declare(
                        &mut ctxt,
                        &mut scope,
                        &ident,
                        "an unknown of the operating point",
                        Symbol::Unknown(operating_point.unknowns.len()),
                    );
                    operating_point.unknowns.push(Unknown {
                        name: ident.to_string(),
                        coordinate,
                    });
                }
            }
            RawSection::Analysis { .. }
            | RawSection::Independent { .. }
            | RawSection::Formulation { .. }
            | RawSection::Constraints { .. } => {}
            RawSection::Period { value, .. } => {
                let mut lowering = Lowering {
                    scope: &scope,
                    ctxt: &mut ctxt,
                    place: Place::Period,
                    dependencies: Dependencies::default(),
                };
                let lowered = lowering.lower(value);
                // A constant period is checked here, where its token is; one that depends on
                // parameters is checked at run time (`floquet_of`). The lowered value is as
                // written, so its depth is bounded by `MAX_NESTING`.
                if lowered
                    .symbols()
                    .iter()
                    .all(|symbol| matches!(symbol, Symbol::Pi))
                {
                    let constant = lowered.eval(&|_| f64::NAN);
                    if !(constant.is_finite() && constant > 0.0) {
                        ctxt.error_spanned(
                            value,
                            format!(
                                "the period is the constant {constant}; a period must be positive"
                            ),
                        );
                    }
                }
                period = Some(lowered);
            }
            RawSection::SmallParameter { value, .. } => {
                let parameter = match value {
                    syn::Expr::Path(path) => path.path.get_ident().and_then(|ident| {
                        match scope.names.get(&ident.to_string()) {
                            Some(Symbol::Parameter(index)) => Some(*index),
                            _ => None,
                        }
                    }),
                    _ => None,
                };
                match parameter {
                    Some(index) => small_parameter = Some(index),
                    None => ctxt.error_spanned(
                        value,
                        "`small_parameter = name;` takes one of the model's parameters",
                    ),
                }
            }
        }
    }
    let independent = independent_rate.map(|(keyword, name, rate)| {
        let rate_value = scope.independent_rate.clone().unwrap_or_else(Expr::zero);
        let expanded = rate_value.symbols();
        if expanded.iter().any(|symbol| matches!(symbol, Symbol::Coordinate(_) | Symbol::Rate(_) | Symbol::Input(_) | Symbol::Time)) {
            ctxt.error_spanned(rate, "the independent variable's rate may depend only on it and on parameters");
        }
        let uses_time = energies.values().chain(&forces).any(|expr| expr.contains(Symbol::Time));
        if uses_time {
            ctxt.error(keyword.span(), format!("with an independent variable, time enters only through `{name}`: `t` cannot appear in the energies or forces"));
        }
        Independent { name: name.to_string(), docs: String::new(), rate: rate_value }
    });
    // The analysis sections refer to everything above, so they are read last, in the order
    // nondimensional, groups, coefficients.
    let mut analysis = Analysis {
        small_parameter,
        period,
        ..Analysis::default()
    };
    let analysis_section = |wanted: &str| {
        raw.sections.iter().find_map(|section| match section {
            RawSection::Analysis { keyword, items } if keyword == wanted => Some((keyword, items)),
            _ => None,
        })
    };
    if let Some((keyword, items)) = analysis_section("nondimensional") {
        analysis.nondimensional =
            lower_nondimensional(keyword, items, &scope, &mut ctxt, coordinates.len());
    }
    if let Some((_, items)) = analysis_section("groups") {
        for item in items {
            let mut lowering = Lowering {
                scope: &scope,
                ctxt: &mut ctxt,
                place: Place::Group,
                dependencies: Dependencies::default(),
            };
            let value = lowering.lower(&item.value);
            declare(
                &mut ctxt,
                &mut scope,
                &item.name,
                "a group",
                Symbol::Group(analysis.groups.len()),
            );
            analysis.groups.push(Definition {
                name: item.name.to_string(),
                docs: doc_text(&item.attrs),
                value,
            });
        }
    }
    if let Some((_, items)) = analysis_section("coefficients") {
        for item in items {
            let mut lowering = Lowering {
                scope: &scope,
                ctxt: &mut ctxt,
                place: Place::Coefficient,
                dependencies: Dependencies::default(),
            };
            let value = lowering.lower(&item.value);
            declare(
                &mut ctxt,
                &mut scope,
                &item.name,
                "a coefficient",
                Symbol::Coefficient(analysis.coefficients.len()),
            );
            analysis.coefficients.push(Definition {
                name: item.name.to_string(),
                docs: doc_text(&item.attrs),
                value,
            });
        }
    }
    let kinetic = energies.remove("kinetic");
    if kinetic.is_none() {
        ctxt.error(
            raw.name.span(),
            format!(
                "model `{}` has no kinetic energy; add `kinetic = …;`",
                raw.name
            ),
        );
    }
    let formulation = lower_formulation(
        &raw,
        &scope,
        &mut ctxt,
        input_rates,
        energies.remove("power").unwrap_or_else(Expr::zero),
        without_operating_point,
    );
    let model = Model {
        name: raw.name.to_string(),
        docs: doc_text(&raw.attrs),
        coordinates,
        parameters,
        inputs,
        definitions,
        kinetic: kinetic.unwrap_or_else(Expr::zero),
        potential: energies.remove("potential").unwrap_or_else(Expr::zero),
        dissipation: energies.remove("dissipation").unwrap_or_else(Expr::zero),
        forces,
        operating_point,
        analysis,
        independent,
        formulation,
    };
    check_constraints(&raw, &model, &mut ctxt);
    check_period(&raw, &mut ctxt);
    let mut messages = Vec::new();
    crate::builder::check_layout(&model, &mut messages);
    for message in messages {
        ctxt.error(raw.name.span(), message);
    }
    ctxt.finish(model)
}

/// A periodic linearisation is analysed at run time (Floquet), so the sections that analyse
/// constant linear equations symbolically do not apply to it.
fn check_period(raw: &RawModel, ctxt: &mut Ctxt) {
    if !raw
        .sections
        .iter()
        .any(|section| matches!(section, RawSection::Period { .. }))
    {
        return;
    }
    for section in &raw.sections {
        let keyword = match section {
            RawSection::Analysis { keyword, .. } | RawSection::SmallParameter { keyword, .. } => {
                keyword
            }
            _ => continue,
        };
        ctxt.error(keyword.span(), format!("`{keyword}` cannot be combined with `period`: a linearisation with periodic coefficients is analysed at run time (Floquet), not symbolically"));
    }
}

/// The polynomial degree of `expr` in the rates as written (definitions expanded), or `None`
/// when a rate stands inside a function, a denominator or a non-integer power.
fn rate_degree(expr: &Expr) -> Option<u32> {
    match expr {
        Expr::Number(_) => Some(0),
        Expr::Symbol(symbol) => Some(u32::from(matches!(symbol, Symbol::Rate(_)))),
        Expr::Add(terms) => terms
            .iter()
            .try_fold(0, |degree, term| Some(degree.max(rate_degree(term)?))),
        Expr::Mul(factors) => factors.iter().try_fold(0u32, |degree, factor| {
            degree.checked_add(rate_degree(factor)?)
        }),
        Expr::Pow(base, exponent) => match (rate_degree(base)?, rate_degree(exponent)?) {
            (0, 0) => Some(0),
            (_, 0) => match **exponent {
                Expr::Number(power) if power.is_integer() && power.numerator() >= 0 => {
                    u32::try_from(power.numerator())
                        .ok()
                        .and_then(|power| rate_degree(base)?.checked_mul(power))
                }
                _ => None,
            },
            _ => None,
        },
        Expr::Call(_, argument) => (rate_degree(argument)? == 0).then_some(0),
    }
}

/// What the constraints need beyond their own expressions: rolling constraints linear in the
/// rates, a `dependent` list that matches them, and no section the constrained derivation does
/// not support.
fn check_constraints(raw: &RawModel, model: &Model, ctxt: &mut Ctxt) {
    let formulation = &model.formulation;
    let raw_constraints: Vec<&RawConstraint> = ["constraints", "rolling"]
        .iter()
        .flat_map(|wanted| {
            raw.sections
                .iter()
                .filter_map(move |section| match section {
                    RawSection::Constraints { keyword, items } if keyword == wanted => {
                        Some(items.iter())
                    }
                    _ => None,
                })
        })
        .flatten()
        .collect();
    for (constraint, item) in formulation.constraints.iter().zip(&raw_constraints) {
        let expanded = model.expand(&constraint.value);
        let symbols = expanded.symbols();
        if constraint.kind == crate::ConstraintKind::Rolling {
            match rate_degree(&expanded) {
                Some(0) => ctxt.error_spanned(&item.value, format!("the rolling constraint `{}` has no rates; a constraint on the coordinates alone belongs in `constraints`", constraint.name)),
                None => ctxt.error_spanned(&item.value, format!("the rolling constraint `{}` is not linear in the rates: a rate stands inside a function, a denominator or a fractional power", constraint.name)),
                // A higher degree as written may still cancel; the derivation decides exactly.
                Some(_) => {}
            }
        } else if !symbols
            .iter()
            .any(|symbol| matches!(symbol, Symbol::Coordinate(_)))
        {
            ctxt.error_spanned(
                &item.value,
                format!(
                    "the constraint `{}` does not involve any coordinate",
                    constraint.name
                ),
            );
        }
    }
    let constrained = !formulation.constraints.is_empty();
    let dependent = raw.sections.iter().find_map(|section| match section {
        RawSection::Formulation { keyword, .. } if keyword == "dependent" => Some(keyword),
        _ => None,
    });
    if let Some(keyword) = dependent {
        let (holonomic, rolling) = (
            formulation.holonomic_count(),
            formulation.constraints.len() - formulation.holonomic_count(),
        );
        if formulation.dependent_coordinates.len() != holonomic
            || formulation.dependent_rates.len() != rolling
        {
            ctxt.error(
                keyword.span(),
                format!(
                    "`dependent` lists one coordinate per holonomic constraint ({holonomic}) and one rate per rolling constraint ({rolling}); it lists {} and {}",
                    formulation.dependent_coordinates.len(),
                    formulation.dependent_rates.len()
                ),
            );
        }
        if let Some(&index) = formulation
            .dependent_rates
            .iter()
            .find(|index| formulation.dependent_coordinates.contains(index))
        {
            ctxt.error(keyword.span(), format!("`{}` is a dependent coordinate, so its rate is dependent already; list another rate", model.coordinates[index].name));
        }
    }
    if !constrained {
        return;
    }
    for section in &raw.sections {
        let keyword = match section {
            RawSection::Independent { keyword, .. }
            | RawSection::SmallParameter { keyword, .. }
            | RawSection::Analysis { keyword, .. } => keyword,
            RawSection::Formulation { keyword, .. }
                if keyword == "speeds"
                    || keyword == "first_order_in"
                    || keyword == "state"
                    || keyword == "prescribed" =>
            {
                keyword
            }
            _ => continue,
        };
        ctxt.error(keyword.span(), format!("`{keyword}` cannot be combined with constraints: a constrained model is linearised at run time, in its independent coordinates and speeds"));
    }
    if let Some(unknown) = model.operating_point.unknowns.first() {
        ctxt.error(raw.name.span(), format!("a constrained model's operating point cannot have unknowns (`{}`); find the point at run time (`lagrange_runtime::constrained_equilibrium`)", unknown.name));
    }
}

/// `speeds { w = … }`, `first_order_in { q, … }` and `state { q, q.dot(), w, … }`.
fn lower_formulation(
    raw: &RawModel,
    scope: &Scope,
    ctxt: &mut Ctxt,
    input_rates: Vec<Option<Expr>>,
    power: Expr,
    without_operating_point: bool,
) -> crate::Formulation {
    let mut formulation = crate::Formulation {
        input_rates,
        power,
        without_operating_point,
        ..Default::default()
    };
    let section = |wanted: &str| {
        raw.sections.iter().find_map(|section| match section {
            RawSection::Formulation { keyword, items } if keyword == wanted => Some(items),
            _ => None,
        })
    };
    let coordinate = |expr: &syn::Expr| match expr {
        syn::Expr::Path(path) => {
            path.path
                .get_ident()
                .and_then(|ident| match scope.names.get(&ident.to_string()) {
                    Some(Symbol::Coordinate(index)) => Some(*index),
                    _ => None,
                })
        }
        _ => None,
    };
    let mut speed_names: BTreeMap<String, usize> = BTreeMap::new();
    for item in section("speeds").into_iter().flatten() {
        let entry = match item {
            syn::Expr::Assign(assign) => match &*assign.left {
                syn::Expr::Path(path) => path
                    .path
                    .get_ident()
                    .map(|ident| (ident.clone(), &*assign.right)),
                _ => None,
            },
            _ => None,
        };
        let Some((name, value)) = entry else {
            ctxt.error_spanned(
                item,
                "a `speeds` entry is `name = value`, linear in the rates it replaces",
            );
            continue;
        };
        if scope.names.contains_key(&name.to_string())
            || speed_names.contains_key(&name.to_string())
        {
            ctxt.error(name.span(), format!("duplicate name `{name}`"));
        }
        let mut lowering = Lowering {
            scope,
            ctxt: &mut *ctxt,
            place: Place::Force,
            dependencies: Dependencies::default(),
        };
        let value = lowering.lower(value);
        speed_names.insert(name.to_string(), formulation.speeds.len());
        formulation.speeds.push(Definition {
            name: name.to_string(),
            docs: String::new(),
            value,
        });
    }
    // Holonomic constraints first, whatever the order of the sections: the runtime's rows of
    // `C` are `∂Φ/∂q` then the rolling constraints' rate coefficients.
    let mut constraint_names: BTreeMap<String, Span> = BTreeMap::new();
    for (wanted, kind, place) in [
        (
            "constraints",
            crate::ConstraintKind::Holonomic,
            Place::Holonomic,
        ),
        ("rolling", crate::ConstraintKind::Rolling, Place::Rolling),
    ] {
        let items = raw.sections.iter().find_map(|section| match section {
            RawSection::Constraints { keyword, items } if keyword == wanted => Some(items),
            _ => None,
        });
        for item in items.into_iter().flatten() {
            let name = item.name.to_string();
            if scope.names.contains_key(&name)
                || speed_names.contains_key(&name)
                || constraint_names
                    .insert(name.clone(), item.name.span())
                    .is_some()
            {
                ctxt.error(
                    item.name.span(),
                    format!(
                        "duplicate name `{name}`; a constraint's name also names its multiplier"
                    ),
                );
            }
            let mut lowering = Lowering {
                scope,
                ctxt: &mut *ctxt,
                place,
                dependencies: Dependencies::default(),
            };
            let value = lowering.lower(&item.value);
            formulation.constraints.push(crate::Constraint {
                name,
                docs: doc_text(&item.attrs),
                kind,
                value,
            });
        }
    }
    for item in section("dependent").into_iter().flatten() {
        match item {
            syn::Expr::MethodCall(call) if call.method == "dot" && call.args.is_empty() => {
                match coordinate(&call.receiver) {
                    Some(index) if formulation.dependent_rates.contains(&index) => ctxt.error_spanned(item, "this rate is listed twice"),
                    Some(index) => formulation.dependent_rates.push(index),
                    None => ctxt.error_spanned(item, "`dependent` lists coordinates `q` (determined by the holonomic constraints) and rates `q.dot()` (determined by the rolling ones)"),
                }
            }
            _ => match coordinate(item) {
                Some(index) if formulation.dependent_coordinates.contains(&index) => ctxt.error_spanned(item, "this coordinate is listed twice"),
                Some(index) => formulation.dependent_coordinates.push(index),
                None => ctxt.error_spanned(item, "`dependent` lists coordinates `q` (determined by the holonomic constraints) and rates `q.dot()` (determined by the rolling ones)"),
            },
        }
    }
    for item in section("first_order_in").into_iter().flatten() {
        match coordinate(item) {
            Some(index) => formulation.linear_in.push(index),
            None => ctxt.error_spanned(item, "`first_order_in` lists generalized coordinates"),
        }
    }
    for item in section("state").into_iter().flatten() {
        let entry =
            match item {
                syn::Expr::MethodCall(call) if call.method == "dot" && call.args.is_empty() => {
                    coordinate(&call.receiver).map(crate::StateEntry::Rate)
                }
                syn::Expr::Path(path) => coordinate(item)
                    .map(crate::StateEntry::Coordinate)
                    .or_else(|| {
                        path.path
                            .get_ident()
                            .and_then(|ident| speed_names.get(&ident.to_string()))
                            .map(|&index| crate::StateEntry::Speed(index))
                    }),
                _ => None,
            };
        match entry {
            Some(entry) => formulation.state_layout.push(entry),
            None => ctxt.error_spanned(
                item,
                "a `state` entry is a coordinate `q`, its rate `q.dot()` or a speed",
            ),
        }
    }
    formulation
}

/// `nondimensional { time = s * t, energy = …, q = scale, … }`.
fn lower_nondimensional(
    keyword: &Ident,
    items: &[RawAssignment],
    scope: &Scope,
    ctxt: &mut Ctxt,
    coordinates: usize,
) -> Option<Nondimensional> {
    let mut time_rate = None;
    let mut energy = None;
    let mut coordinate_scales = vec![Expr::one(); coordinates];
    let mut assigned = BTreeMap::new();
    for item in items {
        let name = item.name.to_string();
        if assigned.insert(name.clone(), ()).is_some() {
            ctxt.error(
                item.name.span(),
                format!("`{name}` is given twice in `nondimensional`"),
            );
            continue;
        }
        let mut lowering = Lowering {
            scope,
            ctxt: &mut *ctxt,
            place: Place::Scale,
            dependencies: Dependencies::default(),
        };
        let value = lowering.lower(&item.value);
        let uses_time = lowering.dependencies.state;
        match (name.as_str(), scope.names.get(&name)) {
            ("time", _) => match rate_of_time(&value) {
                Some(rate) => time_rate = Some(rate),
                None => ctxt.error_spanned(&item.value, "write the nondimensional time as a constant rate times `t`, e.g. `time = s * t`"),
            },
            (_, _) if uses_time => ctxt.error_spanned(&item.value, "a nondimensional scale must be a constant: it cannot depend on time"),
            ("energy", _) => energy = Some(value),
            (_, Some(Symbol::Coordinate(index))) => coordinate_scales[*index] = value,
            _ => ctxt.error(item.name.span(), format!("`{name}` is not `time`, `energy` or a generalized coordinate; `nondimensional` takes `time = rate * t`, `energy = …` and `q = scale` for coordinates")),
        }
    }
    match (time_rate, energy) {
        (Some(time_rate), Some(energy)) => Some(Nondimensional {
            time_rate,
            energy,
            coordinate_scales,
        }),
        (time_rate, energy) => {
            let missing: Vec<&str> = [
                (time_rate.is_none(), "`time = rate * t`"),
                (energy.is_none(), "`energy = …`"),
            ]
            .into_iter()
            .filter(|(absent, _)| *absent)
            .map(|(_, what)| what)
            .collect();
            ctxt.error(
                keyword.span(),
                format!("`nondimensional` needs {}", missing.join(" and ")),
            );
            None
        }
    }
}

/// `rate` when `value` is `rate · t` with `rate` free of `t`.
fn rate_of_time(value: &Expr) -> Option<Expr> {
    // With an independent variable ν the analysed time may be written in it: `time = nu`.
    let is_time = |expr: &Expr| matches!(expr, Expr::Symbol(Symbol::Time | Symbol::Independent));
    let constant =
        |expr: &Expr| !expr.contains(Symbol::Time) && !expr.contains(Symbol::Independent);
    match value {
        expr if is_time(expr) => Some(Expr::one()),
        Expr::Mul(factors) if factors.iter().filter(|factor| is_time(factor)).count() == 1 => {
            let rest: Vec<Expr> = factors
                .iter()
                .filter(|factor| !is_time(factor))
                .cloned()
                .collect();
            rest.iter().all(constant).then(|| Expr::product(rest))
        }
        _ => None,
    }
}

/// Lowers the operating point; returns the unknowns it declares (`l = solve(l_eq)`), with their
/// coordinates, for the caller to add to the scope.
fn lower_operating_point(
    items: &[syn::Expr],
    scope: &Scope,
    ctxt: &mut Ctxt,
    operating_point: &mut OperatingPoint,
) -> Vec<(Ident, usize)> {
    let malformed = "an operating-point entry is `q = value`, `q = solve(name)`, `q.dot() = value` or `input = value`";
    let mut unknowns: Vec<(Ident, usize)> = Vec::new();
    let mut assigned = BTreeMap::new();
    for item in items {
        let syn::Expr::Assign(assign) = item else {
            ctxt.error_spanned(item, malformed);
            continue;
        };
        let (name, is_rate) = match &*assign.left {
            syn::Expr::Path(path) => (path.path.get_ident().cloned(), false),
            syn::Expr::MethodCall(call) if call.method == "dot" && call.args.is_empty() => {
                match &*call.receiver {
                    syn::Expr::Path(path) => (path.path.get_ident().cloned(), true),
                    _ => (None, true),
                }
            }
            _ => (None, false),
        };
        let Some(name) = name else {
            ctxt.error_spanned(&assign.left, malformed);
            continue;
        };
        if let syn::Expr::Call(call) = &*assign.right {
            if matches!(&*call.func, syn::Expr::Path(path) if path.path.is_ident("solve")) {
                let unknown = match (call.args.len(), call.args.first()) {
                    (1, Some(syn::Expr::Path(path))) => path.path.get_ident().cloned(),
                    _ => None,
                };
                match (unknown, scope.names.get(&name.to_string()), is_rate) {
                    (Some(unknown), Some(Symbol::Coordinate(index)), false) => {
                        operating_point.coordinates[*index] = Expr::Symbol(Symbol::Unknown(unknowns.len()));
                        unknowns.push((unknown, *index));
                    }
                    (None, _, _) => ctxt.error_spanned(&assign.right, "`solve(name)` takes the new name of the unknown value, e.g. `l = solve(l_eq)`"),
                    _ => ctxt.error_spanned(&assign.left, "only a coordinate's value can be solved for: `q = solve(q_eq)`"),
                }
                continue;
            }
        }
        let mut lowering = Lowering {
            scope,
            ctxt: &mut *ctxt,
            place: Place::OperatingPoint,
            dependencies: Dependencies::default(),
        };
        let value = lowering.lower(&assign.right);
        let target = match (scope.names.get(&name.to_string()), is_rate) {
            (Some(Symbol::Coordinate(index)), false) => &mut operating_point.coordinates[*index],
            (Some(Symbol::Coordinate(index)), true) => &mut operating_point.rates[*index],
            (Some(Symbol::Input(index)), false) => &mut operating_point.inputs[*index],
            _ => {
                ctxt.error_spanned(
                    &assign.left,
                    format!(
                        "`{}` is not a coordinate, a coordinate rate or an input; {malformed}",
                        assign.left.to_token_stream()
                    ),
                );
                continue;
            }
        };
        let key = assign.left.to_token_stream().to_string();
        if assigned.insert(key.clone(), ()).is_some() {
            ctxt.error_spanned(
                &assign.left,
                format!("`{key}` is given twice in the operating point"),
            );
            continue;
        }
        *target = value;
    }
    unknowns
}
