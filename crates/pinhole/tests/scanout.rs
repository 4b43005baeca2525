//! Raster scan-out: the stream's timing measured against the published
//! VESA DMT / CEA-861 numbers, raster order and blanking, and the VCD read
//! back by an independent small parser.

use std::collections::HashMap;

use pinhole::output::scanout::{tick_time_ps, write_vcd, Sample, ScanOut, VideoMode};

/// The published numbers, written out again from the standards (not taken
/// from the library): name, pixel clock, H active/fp/sync/bp/total, V
/// active/fp/sync/bp/total, sync polarity (both the same in these modes).
/// Name, pixel clock (Hz), H, V, sync polarity.
type Published = (&'static str, u64, [u32; 5], [u32; 5], bool);

const PUBLISHED: [Published; 4] = [
    (
        "640x480@60",
        25_175_000,
        [640, 16, 96, 48, 800],
        [480, 10, 2, 33, 525],
        false,
    ),
    (
        "800x600@60",
        40_000_000,
        [800, 40, 128, 88, 1056],
        [600, 1, 4, 23, 628],
        true,
    ),
    (
        "1280x720@60",
        74_250_000,
        [1280, 110, 40, 220, 1650],
        [720, 5, 5, 20, 750],
        true,
    ),
    (
        "1920x1080@60",
        148_500_000,
        [1920, 88, 44, 148, 2200],
        [1080, 4, 5, 36, 1125],
        true,
    ),
];

fn test_image(w: u32, h: u32) -> Vec<u8> {
    (0..w * h)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            [(x * 7 + y) as u8, (y * 5) as u8, (x ^ y) as u8]
        })
        .collect()
}

/// Ticks at which a signal goes from its idle level to asserted.
fn leading_edges(samples: &[Sample], level: impl Fn(&Sample) -> bool, positive: bool) -> Vec<u64> {
    samples
        .windows(2)
        .filter(|p| level(&p[0]) != positive && level(&p[1]) == positive)
        .map(|p| p[1].tick)
        .collect()
}

#[test]
fn timings_measured_from_the_stream_equal_the_published_numbers() {
    for (name, clock, h, v, positive) in PUBLISHED {
        let mode: VideoMode = name.parse().unwrap();
        assert_eq!(mode.pixel_clock_hz, clock, "{name}");
        let image = test_image(h[0], v[0]);
        // Two frames, so the frame period can be measured between edges.
        let samples: Vec<Sample> = ScanOut::new(mode, h[0], v[0], &image, 2).unwrap().collect();
        let frame = (h[4] * v[4]) as u64;
        assert_eq!(samples.len() as u64, 2 * frame, "{name}");
        for (i, s) in samples.iter().enumerate() {
            assert_eq!(s.tick, i as u64);
        }
        // Line length: between horizontal sync leading edges.
        let hs = leading_edges(&samples, |s| s.hsync, positive);
        assert_eq!(hs.len() as u32, 2 * v[4], "{name}: one pulse per line");
        assert!(
            hs.windows(2).all(|p| p[1] - p[0] == h[4] as u64),
            "{name}: line length"
        );
        // Pulse width, and front porch: from the end of the active part of
        // the line to the leading edge.
        let line0 = &samples[..h[4] as usize];
        let asserted = line0.iter().filter(|s| s.hsync == positive).count();
        assert_eq!(asserted as u32, h[2], "{name}: hsync width");
        assert_eq!(hs[0] as u32, h[0] + h[1], "{name}: h front porch");
        // Back porch: from the trailing edge to the next visible pixel.
        let trailing = hs[0] as usize + asserted;
        assert_ne!(samples[trailing].hsync, positive);
        let next_active = (trailing..samples.len())
            .find(|&i| !samples[i].blank)
            .unwrap();
        assert_eq!(
            (next_active - trailing) as u32,
            h[3],
            "{name}: h back porch"
        );
        // Frame length and vertical sync width.
        let vs = leading_edges(&samples, |s| s.vsync, positive);
        assert_eq!(vs.len(), 2, "{name}: one vertical pulse per frame");
        assert_eq!(vs[1] - vs[0], frame, "{name}: frame length");
        let v_asserted = samples[..frame as usize]
            .iter()
            .filter(|s| s.vsync == positive)
            .count();
        assert_eq!(
            v_asserted as u64,
            (v[2] * h[4]) as u64,
            "{name}: vsync width"
        );
        // The pulse starts at the leading edge of hsync on line active + fp.
        assert_eq!(
            vs[0],
            ((v[0] + v[1]) * h[4] + h[0] + h[1]) as u64,
            "{name}: v front porch"
        );
        // Lines that hold a vertical-sync tick: v sync + 1 (the pulse starts
        // and ends mid-line, at the hsync edge), and the back porch follows.
        let last_v = samples[..frame as usize]
            .iter()
            .rfind(|s| s.vsync == positive)
            .unwrap();
        assert_eq!(
            last_v.y,
            v[0] + v[1] + v[2],
            "{name}: pulse ends on the next line"
        );
        // Vertical back porch: the lines from the one where the pulse ends
        // (at the hsync edge) to the next frame's first visible line.
        let next_visible = samples[last_v.tick as usize..]
            .iter()
            .find(|s| !s.blank)
            .unwrap();
        let lines = next_visible.tick / h[4] as u64 - last_v.tick / h[4] as u64;
        assert_eq!(lines as u32, v[3], "{name}: v back porch");

        // Blank exactly outside the active area, every visible pixel once,
        // in raster order, with the image's bytes; black while blank.
        let mut expected = (0..v[0]).flat_map(|y| (0..h[0]).map(move |x| (x, y)));
        for s in &samples[..frame as usize] {
            assert_eq!(
                s.blank,
                s.x >= h[0] || s.y >= v[0],
                "{name}: blank at {s:?}"
            );
            if s.blank {
                assert_eq!(s.rgb, [0; 3]);
                continue;
            }
            assert_eq!(expected.next(), Some((s.x, s.y)), "{name}: raster order");
            let i = 3 * (s.y * h[0] + s.x) as usize;
            assert_eq!(s.rgb, [image[i], image[i + 1], image[i + 2]]);
        }
        assert_eq!(expected.next(), None, "{name}: every visible pixel");
    }
}

#[test]
fn refresh_rates() {
    let hz = |n: &str| n.parse::<VideoMode>().unwrap().refresh_hz();
    assert!((hz("640x480@60") - 59.94).abs() < 0.01);
    assert!((hz("800x600@60") - 60.317).abs() < 0.001);
    assert!((hz("1280x720@60") - 60.0).abs() < 1e-9);
    assert!((hz("1920x1080@60") - 60.0).abs() < 1e-9);
}

/// A small VCD reader: the header's variables, then value changes per
/// timestamp, replayed into per-tick values.
struct Vcd {
    timescale: String,
    vars: HashMap<String, (String, u32)>, // id -> (name, width)
    /// (time, id, value) in file order.
    changes: Vec<(u64, String, u32)>,
    times: Vec<u64>,
}

fn parse_vcd(text: &str) -> Vcd {
    let mut vcd = Vcd {
        timescale: String::new(),
        vars: HashMap::new(),
        changes: vec![],
        times: vec![],
    };
    let mut tokens = text.split_whitespace().peekable();
    // Header: $keyword ... $end sections until $enddefinitions.
    loop {
        let kw = tokens.next().expect("the header ends with $enddefinitions");
        assert!(kw.starts_with('$'), "header token {kw}");
        let body: Vec<&str> = tokens.by_ref().take_while(|t| *t != "$end").collect();
        match kw {
            "$timescale" => vcd.timescale = body.concat(),
            "$var" => {
                assert!(body.len() >= 4, "$var {body:?}");
                assert_eq!(body[0], "wire");
                let width: u32 = body[1].parse().unwrap();
                vcd.vars
                    .insert(body[2].to_string(), (body[3].to_string(), width));
            }
            "$enddefinitions" => break,
            _ => {}
        }
    }
    let mut now = None;
    while let Some(t) = tokens.next() {
        if let Some(time) = t.strip_prefix('#') {
            let time: u64 = time.parse().unwrap();
            vcd.times.push(time);
            now = Some(time);
        } else if t == "$dumpvars" || t == "$end" {
            continue;
        } else if let Some(bits) = t.strip_prefix('b') {
            let id = tokens.next().unwrap();
            let v = u32::from_str_radix(bits, 2).unwrap();
            assert_eq!(vcd.vars[id].1 as usize, bits.len());
            vcd.changes.push((now.unwrap(), id.to_string(), v));
        } else {
            let (v, id) = t.split_at(1);
            assert!(v == "0" || v == "1", "scalar change {t}");
            assert_eq!(vcd.vars[id].1, 1);
            vcd.changes
                .push((now.unwrap(), id.to_string(), v.parse().unwrap()));
        }
    }
    vcd
}

#[test]
fn the_vcd_parses_and_replays_to_the_stream() {
    let mode: VideoMode = "custom:6,2,3,1,4,1,2,1,1000000,-,+".parse().unwrap();
    let image = test_image(6, 4);
    let scan = ScanOut::new(mode, 6, 4, &image, 2).unwrap();
    let mut bytes = vec![];
    write_vcd(scan.clone(), &mut bytes).unwrap();
    let text = String::from_utf8(bytes.clone()).unwrap();
    let vcd = parse_vcd(&text);
    assert_eq!(vcd.timescale, "1ps");
    let names: Vec<&str> = {
        let mut n: Vec<&str> = vcd.vars.values().map(|(n, _)| n.as_str()).collect();
        n.sort();
        n
    };
    assert_eq!(names, ["b", "blank", "g", "hsync", "r", "vsync"]);
    assert!(
        vcd.times.windows(2).all(|p| p[0] < p[1]),
        "timestamps increase"
    );
    assert_eq!(vcd.times[0], 0);
    let samples: Vec<Sample> = scan.collect();
    // The last timestamp is where the last tick ends: 2 frames of 12 × 8 ticks at 1 µs.
    assert_eq!(*vcd.times.last().unwrap(), 2 * 12 * 8 * 1_000_000);
    // Replay: the value of each signal at each tick's start.
    let id_of = |name: &str| {
        vcd.vars
            .iter()
            .find(|(_, v)| v.0 == name)
            .unwrap()
            .0
            .clone()
    };
    let mut state: HashMap<String, u32> = HashMap::new();
    let mut k = 0;
    for s in &samples {
        let t = tick_time_ps(s.tick, mode.pixel_clock_hz);
        while k < vcd.changes.len() && vcd.changes[k].0 <= t {
            state.insert(vcd.changes[k].1.clone(), vcd.changes[k].2);
            k += 1;
        }
        let get = |n: &str| state[&id_of(n)];
        assert_eq!(get("hsync") == 1, s.hsync, "{s:?}");
        assert_eq!(get("vsync") == 1, s.vsync, "{s:?}");
        assert_eq!(get("blank") == 1, s.blank, "{s:?}");
        assert_eq!(
            [get("r"), get("g"), get("b")],
            s.rgb.map(u32::from),
            "{s:?}"
        );
    }
    assert_eq!(k, vcd.changes.len(), "no change after the last tick");
    // Deterministic: the same bytes again.
    let mut again = vec![];
    write_vcd(ScanOut::new(mode, 6, 4, &image, 2).unwrap(), &mut again).unwrap();
    assert_eq!(again, bytes);
}
