//! Where an export goes: natively a file in the current directory, in the
//! browser a download (a Blob behind an object URL, clicked through a
//! hidden anchor). Both return a line for the reader saying what happened.

/// Saves `bytes` as `name` and says where.
#[cfg(not(target_arch = "wasm32"))]
pub fn save(name: &str, bytes: &[u8], _mime: &str) -> String {
    let path = std::env::current_dir().map_or_else(|_| name.into(), |d| d.join(name));
    match std::fs::write(&path, bytes) {
        Ok(()) => format!("wrote {}", path.display()),
        Err(e) => format!("could not write {}: {e}", path.display()),
    }
}

/// Offers `bytes` as a download named `name` and says so.
#[cfg(target_arch = "wasm32")]
pub fn save(name: &str, bytes: &[u8], mime: &str) -> String {
    match download(name, bytes, mime) {
        Ok(()) => format!("downloaded {name}"),
        Err(e) => format!("could not download {name}: {e:?}"),
    }
}

#[cfg(target_arch = "wasm32")]
fn download(name: &str, bytes: &[u8], mime: &str) -> Result<(), web_sys::wasm_bindgen::JsValue> {
    use web_sys::js_sys::{Array, Uint8Array};
    use web_sys::wasm_bindgen::JsCast as _;

    let parts = Array::new();
    parts.push(&Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)?;
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or_else(|| web_sys::wasm_bindgen::JsValue::from_str("no document"))?;
    let anchor: web_sys::HtmlAnchorElement = document.create_element("a")?.dyn_into()?;
    anchor.set_href(&url);
    anchor.set_download(name);
    anchor.click();
    web_sys::Url::revoke_object_url(&url)?;
    Ok(())
}
