// Exclusive prefix sum of u32, in place, 256 per workgroup; block totals go to `sums`,
// which the host scans the same way one level up, then adds back (scan_add).

struct ScanParams { n: u32, p1: u32, p2: u32, p3: u32 }

@group(0) @binding(0) var<uniform> S: ScanParams;
@group(0) @binding(1) var<storage, read_write> data: array<u32>;
@group(0) @binding(2) var<storage, read_write> sums: array<u32>;

var<workgroup> t: array<u32, 256>;

@compute @workgroup_size(256)
fn scan_block(@builtin(global_invocation_id) gid: vec3<u32>,
              @builtin(local_invocation_id) lid: vec3<u32>,
              @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    var x = 0u;
    if (i < S.n) { x = data[i]; }
    t[lid.x] = x;
    workgroupBarrier();
    for (var o = 1u; o < 256u; o = o << 1u) {
        var y = 0u;
        if (lid.x >= o) { y = t[lid.x - o]; }
        workgroupBarrier();
        t[lid.x] = t[lid.x] + y;
        workgroupBarrier();
    }
    if (i < S.n) { data[i] = t[lid.x] - x; }
    if (lid.x == 255u) { sums[wid.x] = t[255]; }
}

@compute @workgroup_size(256)
fn scan_add(@builtin(global_invocation_id) gid: vec3<u32>,
            @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    if (i < S.n) { data[i] = data[i] + sums[wid.x]; }
}
