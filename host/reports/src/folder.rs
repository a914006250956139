//! The folder a report writes into, checked before any work starts.

use vibro::Error;

/// Creates the output folder if needed and checks that it is writable, so that a command fails
/// with a clear message before its work rather than after it.
pub fn prepare_out_dir(out: &std::path::Path) -> Result<(), Error> {
    let refuse = |why: String| Error::invalid(vibro_core::Param::Folder, why);
    std::fs::create_dir_all(out).map_err(|e| {
        refuse(format!(
            "{}: cannot create the directory: {e}",
            out.display()
        ))
    })?;
    let probe = out.join(".vibro-write-test");
    std::fs::write(&probe, b"")
        .map_err(|e| refuse(format!("{}: not writable: {e}", out.display())))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
