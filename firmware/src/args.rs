//! The program's command line, through semihosting (`SYS_GET_CMDLINE`): QEMU passes the words
//! of `-semihosting-config ...,arg=<word>` (without any, the kernel's path).

/// True when `word` is one of the command line's space-separated words.
pub fn given(word: &str) -> bool {
    let mut buf = [0u8; 128];
    // The call's parameter block: the buffer and its length (set to the length written).
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: GET_CMDLINE writes at most `block[1]` bytes to `block[0]`, both valid here.
    let failed = unsafe {
        cortex_m_semihosting::syscall1(
            cortex_m_semihosting::nr::GET_CMDLINE,
            block.as_mut_ptr() as usize,
        )
    };
    if failed != 0 {
        return false;
    }
    let len = block[1].min(buf.len());
    buf.get(..len)
        .unwrap_or_default()
        .split(|&b| b == b' ' || b == 0)
        .any(|w| w == word.as_bytes())
}
