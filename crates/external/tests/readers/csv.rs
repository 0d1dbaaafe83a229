//! CSV in both layouts (one file per snapshot, one file of many) and the
//! refusals.

use external::{open, Format, ReadError};

use crate::{count, scratch};

#[test]
fn csv_one_file_per_snapshot_paraview_headers() {
    let d = scratch("csv1");
    for (k, t) in [(0, 0.5), (1, 1.0)] {
        std::fs::write(
            d.join(format!("snap_{k}.csv")),
            format!(
                "\"Points:0\",\"Points:1\",\"Points:2\",\"Vel:0\",\"Vel:1\",\"Vel:2\",\"Rhop\",\"Type\",\"Idp\",\"Time\"\n\
                 0.1,0,0.01,0.3,0,0.001,1000,3,0,{t}\n0.2,0,0.02,0.4,0,0.002,1001,3,1,{t}\n0.3,0,-0.01,0,0,0,1000,0,2,{t}\n"
            ),
        )
        .unwrap();
    }
    let s = open(&d, Format::Auto).unwrap();
    assert_eq!(s.format, Format::Csv);
    assert_eq!(s.entries.len(), 2);
    let snap = s.load(1).unwrap();
    assert_eq!(snap.time, Some(1.0));
    assert_eq!(snap.pos[2], vec![0.01, 0.02, -0.01]);
    assert_eq!(snap.vel[0], vec![0.3, 0.4, 0.0]);
    assert_eq!(count(&snap, "fluid"), 2);
    assert_eq!(snap.fields["rho"], vec![1000.0, 1001.0, 1000.0]);
}

#[test]
fn csv_one_file_many_snapshots_and_no_kind() {
    let d = scratch("csv2");
    let f = d.join("all.csv");
    std::fs::write(
        &f,
        "t;x [m];z [m];u [m/s];w [m/s]\n0.2;1;2;3;4\n0.1;5;6;7;8\n0.2;9;10;11;12\n",
    )
    .unwrap();
    let s = open(&f, Format::Auto).unwrap();
    assert_eq!(s.entries.len(), 2);
    assert_eq!(s.entries[0].time, Some(0.1));
    assert_eq!((s.entries[1].index, s.entries[1].time), (1, Some(0.2)));
    let later = s.load(1).unwrap();
    assert_eq!(later.pos[0], vec![1.0, 9.0]);
    assert_eq!(later.vel[2], vec![4.0, 12.0]);
    assert_eq!(later.kind_labels, vec!["unknown".to_string()]);
    assert!(later.kind_source.contains("unknown"));
    let first = s.load(0).unwrap();
    assert_eq!(first.pos[2], vec![6.0]);
}

#[test]
fn csv_without_velocity_or_positions_is_refused() {
    let d = scratch("csv3");
    let f = d.join("a.csv");
    std::fs::write(&f, "x,z,u\n1,2,3\n").unwrap();
    let e = open(&f, Format::Csv).unwrap_err();
    assert!(
        matches!(e, ReadError::Missing { .. }) && e.to_string().contains("velocity component w"),
        "{e}"
    );
    let f = d.join("b.csv");
    std::fs::write(&f, "u,w\n1,2\n").unwrap();
    let e = open(&f, Format::Csv).unwrap_err();
    assert!(e.to_string().contains("positions"), "{e}");
    let f = d.join("c.csv");
    std::fs::write(&f, "x,z,u,w\n1,2,3,4\n1,2,oops,4\n").unwrap();
    let e = open(&f, Format::Csv).unwrap().load(0).unwrap_err();
    assert!(
        e.to_string().contains("line 3") && e.to_string().contains("oops"),
        "{e}"
    );
}
