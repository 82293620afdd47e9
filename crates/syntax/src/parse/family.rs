//! A family of variants: one raw model per variant, each every shared section and its own in
//! source order, lowered one by one; an error in a shared section is reported once.

use super::lower::lower;
use super::raw::{RawInvocation, RawItem, RawModel};
use crate::model::Model;

/// The models of an invocation: its one model, or one per variant.
pub(super) fn lower_invocation(raw: RawInvocation) -> syn::Result<Vec<Model>> {
    if let Some((attrs, name)) = raw.head {
        let sections = raw
            .items
            .into_iter()
            .map(|item| match item {
                RawItem::Shared(section) | RawItem::Own(_, section) => section,
            })
            .collect();
        return lower(RawModel { attrs, name, sections }).map(|model| vec![model]);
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
        match lower(RawModel { attrs: variant.attrs, name: variant.name, sections }) {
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
