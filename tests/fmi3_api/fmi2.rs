//! The FMI 2.0 FMU of a model through its C API: the default experiment's outputs, as bits.

use super::*;
type L2 = unsafe extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char);
#[repr(C)]
struct Cb {
    logger: Option<L2>,
    a: *const c_void,
    f: *const c_void,
    s: *const c_void,
    env: *mut c_void,
}
unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: i32,
    _: *const c_char,
    _: *const c_char,
) {
}

pub fn trace(id: &str, outs: &[u32], n: usize) -> Vec<Vec<u64>> {
    let path = capi::root().join(format!("target/fmu/{id}.fmu"));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    let mut so = Vec::new();
    let (platform, ext) = capi::PLATFORM;
    zip.by_name(&format!("binaries/{platform}/{id}.{ext}"))
        .unwrap()
        .read_to_end(&mut so)
        .unwrap();
    let dir = tmp_dir("fmi2", id);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{id}.{ext}"));
    std::fs::write(&file, &so).unwrap();
    let lib = unsafe { libloading::Library::new(&file) }.unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let guid = CString::new(doc.root_element().attribute("guid").unwrap()).unwrap();
    let cb = Cb {
        logger: Some(quiet),
        a: null(),
        f: null(),
        s: null(),
        env: null_mut(),
    };
    type FI = unsafe extern "C" fn(
        *const c_char,
        i32,
        *const c_char,
        *const c_char,
        *const Cb,
        i32,
        i32,
    ) -> Inst;
    type Fse = unsafe extern "C" fn(Inst, i32, f64, f64, i32, f64) -> i32;
    type FG = unsafe extern "C" fn(Inst, *const u32, usize, *mut f64) -> i32;
    type FS = unsafe extern "C" fn(Inst, f64, f64, i32) -> i32;
    unsafe {
        let inst: FI = *lib.get(b"fmi2Instantiate\0").unwrap();
        let setup: Fse = *lib.get(b"fmi2SetupExperiment\0").unwrap();
        let enter: F0 = *lib.get(b"fmi2EnterInitializationMode\0").unwrap();
        let exit: F0 = *lib.get(b"fmi2ExitInitializationMode\0").unwrap();
        let get: FG = *lib.get(b"fmi2GetReal\0").unwrap();
        let step: FS = *lib.get(b"fmi2DoStep\0").unwrap();
        let free: unsafe extern "C" fn(Inst) = *lib.get(b"fmi2FreeInstance\0").unwrap();
        let name = CString::new("i").unwrap();
        let c = inst(name.as_ptr(), 1, guid.as_ptr(), null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(enter(c), OK);
        assert_eq!(exit(c), OK);
        let mut out = Vec::new();
        let h = 1e-3;
        for k in 0..n {
            assert!(step(c, k as f64 * h, h, 1) <= 1);
            let mut v = vec![0.0; outs.len()];
            assert!(get(c, outs.as_ptr(), outs.len(), v.as_mut_ptr()) <= 1);
            out.push(v.iter().map(|x| x.to_bits()).collect());
        }
        free(c);
        out
    }
}
