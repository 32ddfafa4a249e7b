//! Variants: named patches applied to the merged syntax tree before lowering, so a variant is
//! checked exactly like the base task. A patch is written in the file's own syntax:
//! - `a.b.c = value` sets (or adds) property `c` in the block found by path `a.b`;
//! - `kind label { ... }` merges into the block of that kind and label (recursively), or adds it;
//! - `remove a.b.c` deletes the block or property at the path;
//! - `let x = ...` replaces the constant `x` (everything that uses it follows);
//! - `repeat` and `forbid` entries are added as written.
//!
//! A path segment names a block by kind (`joint_limits`), by kind then label
//! (`object.door`), or by label alone when unique (`object.valve.spoke`).

use crate::diagnostic::{Code, Diagnostic};
use crate::span::{Span, Spanned};
use crate::suggest;
use crate::syntax::{Block, Entry, Path, Property};
use std::sync::Arc;

/// Apply the entries of a `variant` block to the top-level entries.
pub fn apply(top: &mut Vec<Entry>, patch: &Block, diags: &mut Vec<Diagnostic>) {
    for e in patch.entries.iter() {
        match e {
            Entry::Let(l) => match top
                .iter_mut()
                .find(|t| matches!(t, Entry::Let(x) if x.name.value == l.name.value))
            {
                Some(slot) => *slot = e.clone(),
                None => top.push(e.clone()),
            },
            _ => apply_entry(top, e, diags),
        }
    }
}

fn apply_entry(container: &mut Vec<Entry>, e: &Entry, diags: &mut Vec<Diagnostic>) {
    match e {
        Entry::Property(p) => set_property(container, p, &p.key.segments, diags),
        Entry::Block(b) => merge_block(container, b, diags),
        Entry::Remove(r) => remove(container, &r.path, diags),
        Entry::Use(u) => diags.push(Diagnostic::error(
            Code::UseMisplaced,
            u.span,
            "`use` is only allowed at the top level of a file",
        )),
        Entry::Let(l) => diags.push(Diagnostic::error(
            Code::Misplaced,
            l.span,
            "`let` is only allowed at the top level of a variant",
        )),
        Entry::Bad(_) => {}
        Entry::Repeat(_) | Entry::Forbid(_) => container.push(e.clone()),
    }
}

fn merge_block(container: &mut Vec<Entry>, b: &Block, diags: &mut Vec<Diagnostic>) {
    let label = b
        .label
        .as_ref()
        .map(|l| (l.name.value.clone(), l.index.is_some()));
    let found = container.iter_mut().find_map(|t| match t {
        Entry::Block(tb)
            if tb.kind.value == b.kind.value
                && tb
                    .label
                    .as_ref()
                    .map(|l| (l.name.value.clone(), l.index.is_some()))
                    == label =>
        {
            Some(tb)
        }
        _ => None,
    });
    match found {
        Some(target) => {
            for inner in b.entries.iter() {
                apply_entry(Arc::make_mut(&mut target.entries), inner, diags);
            }
        }
        None => container.push(Entry::Block(b.clone())),
    }
}

/// Where a path segment (or two) lands among a container's blocks.
fn find_block(container: &[Entry], segs: &[Spanned<String>]) -> Option<(usize, usize)> {
    let blocks = || {
        container.iter().enumerate().filter_map(|(i, e)| {
            if let Entry::Block(b) = e {
                Some((i, b))
            } else {
                None
            }
        })
    };
    let label_is = |b: &Block, n: &str| {
        b.label
            .as_ref()
            .is_some_and(|l| l.name.value == n && l.index.is_none())
    };
    let s0 = &segs[0].value;
    if let Some(s1) = segs.get(1)
        && let Some((i, _)) = blocks().find(|(_, b)| b.kind.value == *s0 && label_is(b, &s1.value))
    {
        return Some((i, 2));
    }
    let by_kind: Vec<usize> = blocks()
        .filter(|(_, b)| b.kind.value == *s0)
        .map(|(i, _)| i)
        .collect();
    if by_kind.len() == 1 {
        return Some((by_kind[0], 1));
    }
    let by_label: Vec<usize> = blocks()
        .filter(|(_, b)| label_is(b, s0))
        .map(|(i, _)| i)
        .collect();
    if by_label.len() == 1 {
        return Some((by_label[0], 1));
    }
    None
}

fn names_here(container: &[Entry]) -> Vec<String> {
    let mut out = Vec::new();
    for e in container {
        match e {
            Entry::Block(b) => {
                out.push(b.kind.value.clone());
                if let Some(l) = &b.label {
                    out.push(l.name.value.clone());
                }
            }
            Entry::Property(p) => out.push(p.key.text()),
            _ => {}
        }
    }
    out
}

fn not_found(container: &[Entry], seg: &Spanned<String>, full: Span) -> Diagnostic {
    let names = names_here(container);
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let (s, help) = suggest::help_for(&seg.value, &refs, "block or property");
    let mut d = Diagnostic::error(
        Code::VariantPath,
        seg.span,
        format!("`{}` matches no block or property here", seg.value),
    )
    .with_label(full, "in this path")
    .with_help(help);
    if let Some(s) = s {
        d = d.with_suggestion(seg.span, s);
    }
    d
}

/// Walk `segs` through nested blocks; returns the container at the end.
fn walk<'c>(
    mut container: &'c mut Vec<Entry>,
    mut segs: &[Spanned<String>],
    full: Span,
    diags: &mut Vec<Diagnostic>,
) -> Option<&'c mut Vec<Entry>> {
    while !segs.is_empty() {
        let Some((i, used)) = find_block(container, segs) else {
            diags.push(not_found(container, &segs[0], full));
            return None;
        };
        segs = &segs[used..];
        let Entry::Block(b) = &mut container[i] else {
            unreachable!("find_block returns blocks")
        };
        container = Arc::make_mut(&mut b.entries);
    }
    Some(container)
}

fn set_property(
    container: &mut Vec<Entry>,
    p: &Property,
    segs: &[Spanned<String>],
    diags: &mut Vec<Diagnostic>,
) {
    let (last, parents) = segs.split_last().expect("paths have a segment");
    let Some(target) = walk(container, parents, p.key.span, diags) else {
        return;
    };
    let new = Entry::Property(Property {
        key: Path {
            segments: vec![last.clone()],
            span: last.span,
        },
        value: p.value.clone(),
        span: p.span,
    });
    match target.iter_mut().find(|e| matches!(e, Entry::Property(q) if q.key.segments.len() == 1 && q.key.segments[0].value == last.value)) {
        Some(slot) => *slot = new,
        None => target.push(new),
    }
}

fn remove(container: &mut Vec<Entry>, path: &Path, diags: &mut Vec<Diagnostic>) {
    let segs = &path.segments;
    // The longest parent path after which the rest names one block or one property.
    for split in (0..segs.len()).rev() {
        let (parents, rest) = segs.split_at(split);
        let mut probe = Vec::new();
        let Some(target) = walk(container, parents, path.span, &mut probe) else {
            continue;
        };
        if rest.len() == 1
            && let Some(i) = target.iter().position(|e| matches!(e, Entry::Property(q) if q.key.segments.len() == 1 && q.key.segments[0].value == rest[0].value))
        {
            target.remove(i);
            return;
        }
        if let Some((i, used)) = find_block(target, rest)
            && used == rest.len()
        {
            target.remove(i);
            return;
        }
    }
    if walk(container, segs, path.span, diags).is_some() {
        diags.push(Diagnostic::error(
            Code::VariantPath,
            path.span,
            "this path names several entries; add the block's label",
        ));
    }
}
