//! The settings table's parsing: lines `name=value`, each value tried as
//! text (the CLI's and `[render]`'s words) and as the number or boolean a
//! scene file or Python gives; an error or a setting, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pinhole::render::settings::{setting, Value, SETTINGS};
use pinhole::RenderOptions;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut options = RenderOptions::default();
    for line in text.lines() {
        let (name, value) = line.split_once('=').unwrap_or((line, ""));
        let s = setting(name).unwrap_or_else(|| &SETTINGS[name.len() % SETTINGS.len()]);
        let mut values = vec![Value::Text(value.to_string())];
        if let Ok(i) = value.parse::<i64>() {
            values.push(Value::Int(i));
        }
        if let Ok(x) = value.parse::<f64>() {
            values.push(Value::Real(x));
            values.push(Value::List(vec![x; 4]));
        }
        if let Ok(b) = value.parse::<bool>() {
            values.push(Value::Bool(b));
        }
        for v in &values {
            let _ = s.apply(&mut options, v);
            let _ = s.check_text(value);
        }
    }
    // Every setting still shows.
    for s in SETTINGS {
        assert!(options.get(s.name).is_some());
    }
});
