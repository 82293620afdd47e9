//! The token stage, before any syntax is read: the nesting bound and identifier normalisation.

use crate::check;
use proc_macro2::{Span, TokenStream};
use syn::Ident;

/// The deepest nesting a model expression may have: parentheses, brackets and braces inside
/// one another, prefix operators in a row (`- - x`), method calls in a chain (`x.sin().cos()`),
/// and function calls inside one another's arguments. Deeper input is a spanned error, so that
/// no parser or compiler stack can overflow on it.
pub const MAX_NESTING: usize = 64;

/// An identifier's name as rustc sees it: NFC-normalised (rustc normalises identifiers while
/// lexing, so a macro sees NFC; source text read by the xtask may not be), and without `r#`
/// unless it is a keyword, which only the raw form can spell.
pub(super) fn identifier_name(ident: &Ident) -> String {
    use unicode_normalization::UnicodeNormalization;
    let text = ident.to_string();
    match text.strip_prefix("r#") {
        // `r#type` must stay raw: only the raw form can spell a keyword.
        Some(bare) => {
            let bare: String = bare.nfc().collect();
            if check::is_identifier(&bare) {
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
pub(super) fn normalize_identifiers(tokens: TokenStream) -> TokenStream {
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
                let mut rebuilt = proc_macro2::Group::new(group.delimiter(), normalize_identifiers(group.stream()));
                rebuilt.set_span(group.span());
                TokenTree::Group(rebuilt)
            }
            other => other,
        })
        .collect()
}

/// Rejects input nested more than [`MAX_NESTING`] deep, walking the tokens without recursion:
/// groups inside groups, prefix operators in a row, and method calls in a chain.
pub(super) fn check_nesting(tokens: &TokenStream) -> syn::Result<()> {
    use proc_macro2::{Delimiter, TokenTree};
    let too_deep = |span: Span, what: &str| {
        syn::Error::new(
            span,
            format!("nested too deeply: more than {MAX_NESTING} {what}; name intermediate results with `let`"),
        )
    };
    let is_prefix = |token: &TokenTree| matches!(token, TokenTree::Punct(punct) if matches!(punct.as_char(), '-' | '!' | '*' | '&'));
    let is_dot = |token: &TokenTree| matches!(token, TokenTree::Punct(punct) if punct.as_char() == '.');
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
                    return Err(too_deep(group.span(), "levels of parentheses, brackets or braces"));
                }
                stack.push((group.stream().into_iter().collect(), 0));
            }
            TokenTree::Punct(punct) if is_prefix(&token) && (at == 0 || !is_prefix(&level[at - 1])) => {
                // A run of prefix operators parses recursively.
                let run = level[at..].iter().take_while(|next| is_prefix(next)).count();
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
