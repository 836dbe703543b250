//! egui's keys in the consoles' own names: the one bindings table (`tvc_core`'s) says what
//! each does, in the terminal and here alike.

use tvc_core::bindings::Key;

/// egui's key as the consoles' table names it.
pub(crate) fn console_key(key: egui::Key, shift: bool) -> Option<Key> {
    use egui::Key as E;
    let letter = |c: char| Some(Key::Char(if shift { c.to_ascii_uppercase() } else { c }));
    match key {
        E::Space => Some(Key::Char(' ')),
        E::Num0 => Some(Key::Char('0')),
        E::Num1 => Some(Key::Char('1')),
        E::Num2 => Some(Key::Char('2')),
        E::Num3 => Some(Key::Char('3')),
        E::Num4 => Some(Key::Char('4')),
        E::OpenBracket => Some(Key::Char('[')),
        E::CloseBracket => Some(Key::Char(']')),
        E::Questionmark => Some(Key::Char('?')),
        E::Colon => Some(Key::Char(':')),
        E::ArrowUp => Some(Key::Up),
        E::ArrowDown => Some(Key::Down),
        E::ArrowLeft => Some(Key::Left),
        E::ArrowRight => Some(Key::Right),
        E::PageUp => Some(Key::PageUp),
        E::PageDown => Some(Key::PageDown),
        E::Home => Some(Key::Home),
        E::End => Some(Key::End),
        E::F1 => Some(Key::F1),
        E::Enter => Some(Key::Enter),
        k => {
            let name = k.name();
            let mut chars = name.chars();
            match (chars.next(), chars.next()) {
                (Some(c), None) if c.is_ascii_alphabetic() => letter(c.to_ascii_lowercase()),
                _ => None,
            }
        }
    }
}
