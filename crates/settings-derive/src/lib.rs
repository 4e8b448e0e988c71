//! The lab's one list per setting: `#[derive(Settings)]` on a task's configuration struct
//! writes, from each field's one declaration (its doc comment, its type and a `#[setting]`
//! attribute), the struct's `Default`, the command-line flags (a `clap::Args` struct whose
//! every field is an `Option`, with the field's doc as its help), and the overlay of the given
//! flags on a configuration (`crate::tasks::Flags`). A new setting is one field.
//!
//! ```text
//! #[derive(Settings)]
//! #[settings(flags = KartFlags)]
//! pub struct KartConfig {
//!     /// Laps of training data per iteration.
//!     #[setting(default = 1)]
//!     pub train_laps: u64,
//!     /// Who labels the states: pursuit or human.
//!     #[setting(default = KartExpert::Pursuit, arg(value_enum))]
//!     pub expert: KartExpert,
//!     /// The seed of the test laps, when not `seed`'s.
//!     #[setting(default = None, optional)]
//!     pub eval_seed: Option<u64>,
//!     /// A track file's content hash, recorded when the run starts.
//!     #[setting(default = None, no_flag)]
//!     pub track_hash: Option<String>,
//! }
//! ```
//!
//! Field keys: `default = EXPR` (required); `arg(...)`, more of clap's `#[arg]` after `long`;
//! `no_flag`, a recorded field the command line does not set; `optional`, an `Option<T>` field
//! whose flag takes a `T`; `clears(a, b)`, fields reset to their `Default` when the flag is given
//! (a recorded hash of the file the flag replaces).

use proc_macro::TokenStream;
use proc_macro2::TokenStream as Tokens;
use quote::quote;
use syn::punctuated::Punctuated;
use syn::{
    Attribute, Data, DeriveInput, Expr, Fields, GenericArgument, Ident, PathArguments, Token, Type,
};

/// One field's `#[setting(...)]`.
struct Setting {
    default: Expr,
    arg: Tokens,
    flag: bool,
    optional: bool,
    clears: Vec<Ident>,
}

fn setting_of(attrs: &[Attribute], field: &Ident) -> syn::Result<Setting> {
    let attr = attrs
        .iter()
        .find(|a| a.path().is_ident("setting"))
        .ok_or_else(|| {
            syn::Error::new(
                field.span(),
                "every setting needs #[setting(default = ...)]",
            )
        })?;
    let mut setting = Setting {
        default: syn::parse_quote!(()),
        arg: Tokens::new(),
        flag: true,
        optional: false,
        clears: Vec::new(),
    };
    let mut has_default = false;
    attr.parse_nested_meta(|meta| {
        if meta.path.is_ident("default") {
            setting.default = meta.value()?.parse()?;
            has_default = true;
        } else if meta.path.is_ident("arg") {
            let content;
            syn::parenthesized!(content in meta.input);
            setting.arg = content.parse()?;
        } else if meta.path.is_ident("no_flag") {
            setting.flag = false;
        } else if meta.path.is_ident("optional") {
            setting.optional = true;
        } else if meta.path.is_ident("clears") {
            let content;
            syn::parenthesized!(content in meta.input);
            let names = Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
            setting.clears = names.into_iter().collect();
        } else {
            return Err(meta.error("expected default, arg(...), no_flag, optional or clears(...)"));
        }
        Ok(())
    })?;
    if !has_default {
        return Err(syn::Error::new(
            field.span(),
            "#[setting] needs default = ...",
        ));
    }
    Ok(setting)
}

/// `T` of `Option<T>`.
fn inside_option(ty: &Type) -> Option<&Type> {
    let Type::Path(path) = ty else { return None };
    let last = path.path.segments.last()?;
    if last.ident != "Option" {
        return None;
    }
    let PathArguments::AngleBracketed(args) = &last.arguments else {
        return None;
    };
    match args.args.first()? {
        GenericArgument::Type(inner) => Some(inner),
        _ => None,
    }
}

/// Writes `Default`, the flags struct and its `crate::tasks::Flags` overlay (see the crate's
/// documentation).
#[proc_macro_derive(Settings, attributes(settings, setting))]
pub fn derive_settings(input: TokenStream) -> TokenStream {
    match settings(syn::parse_macro_input!(input as DeriveInput)) {
        Ok(tokens) => tokens.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

fn settings(input: DeriveInput) -> syn::Result<Tokens> {
    let config = &input.ident;
    let mut flags_name = None;
    for attr in input.attrs.iter().filter(|a| a.path().is_ident("settings")) {
        attr.parse_nested_meta(|meta| {
            if meta.path.is_ident("flags") {
                flags_name = Some(meta.value()?.parse::<Ident>()?);
                Ok(())
            } else {
                Err(meta.error("expected flags = Name"))
            }
        })?;
    }
    let flags = flags_name.ok_or_else(|| {
        syn::Error::new(
            config.span(),
            "#[settings(flags = Name)] names the flags struct",
        )
    })?;
    let Data::Struct(data) = &input.data else {
        return Err(syn::Error::new(config.span(), "Settings is for structs"));
    };
    let Fields::Named(fields) = &data.fields else {
        return Err(syn::Error::new(
            config.span(),
            "Settings is for structs with named fields",
        ));
    };
    let (mut defaults, mut flag_fields, mut overlays) = (Vec::new(), Vec::new(), Vec::new());
    for field in &fields.named {
        let name = field.ident.as_ref().expect("named");
        let setting = setting_of(&field.attrs, name)?;
        let default = &setting.default;
        defaults.push(quote! { #name: #default });
        if !setting.flag {
            continue;
        }
        let docs: Vec<&Attribute> = field
            .attrs
            .iter()
            .filter(|a| a.path().is_ident("doc"))
            .collect();
        let ty = &field.ty;
        let flag_ty = if setting.optional {
            inside_option(ty)
                .ok_or_else(|| syn::Error::new(name.span(), "optional is for Option<T> fields"))?
        } else {
            ty
        };
        let arg = &setting.arg;
        let arg = if arg.is_empty() {
            quote! { long }
        } else {
            quote! { long, #arg }
        };
        flag_fields.push(quote! {
            #(#docs)*
            #[arg(#arg)]
            // Plain `Option`: clap reads the type by its name.
            pub #name: Option<#flag_ty>
        });
        let value = if setting.optional {
            quote! { Some(v.clone()) }
        } else {
            quote! { v.clone() }
        };
        let clears = &setting.clears;
        overlays.push(quote! {
            if let Some(v) = &self.#name {
                config.#name = #value;
                #(config.#clears = ::std::default::Default::default();)*
                any = true;
            }
        });
    }
    let doc = format!("The command-line flags of [`{config}`]: each of its settings but the recorded ones, given or not.");
    Ok(quote! {
        impl ::std::default::Default for #config {
            fn default() -> Self {
                #config { #(#defaults,)* }
            }
        }

        #[doc = #doc]
        #[derive(clap::Args, Debug, Default)]
        pub struct #flags {
            #(#flag_fields,)*
        }

        impl crate::tasks::Flags<#config> for #flags {
            fn apply(&self, config: &mut #config) -> bool {
                let mut any = false;
                #(#overlays)*
                any
            }
        }
    })
}
