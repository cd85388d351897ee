/* Exclusive prefix sum of n counts by one work-group of DF_SCAN_GROUP
 * work-items, for the ordered compactions of fire.cl and splat.cl:
 * offset[i] = count[0] + ... + count[i - 1], and offset[n] = the total.
 * Each work-item sums a contiguous chunk, one work-item scans the chunk sums,
 * then each work-item writes its chunk's offsets. */
#ifndef DF_SCAN_GROUP
#define DF_SCAN_GROUP 256
#endif

__kernel __attribute__((reqd_work_group_size(DF_SCAN_GROUP, 1, 1)))
void df_exclusive_scan(__global const uint* count, __global uint* offset, const uint n)
{
    __local uint partial[DF_SCAN_GROUP];
    const uint local_id = get_local_id(0);
    const uint chunk = (n + DF_SCAN_GROUP - 1u) / DF_SCAN_GROUP;
    const uint begin = min(local_id * chunk, n);
    const uint end = min(begin + chunk, n);
    uint sum = 0u;
    for (uint i = begin; i < end; ++i) sum += count[i];
    partial[local_id] = sum;
    barrier(CLK_LOCAL_MEM_FENCE);
    if (local_id == 0u) {
        uint running = 0u;
        for (uint i = 0u; i < DF_SCAN_GROUP; ++i) {
            const uint c = partial[i];
            partial[i] = running;
            running += c;
        }
        offset[n] = running;
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    uint running = partial[local_id];
    for (uint i = begin; i < end; ++i) {
        offset[i] = running;
        running += count[i];
    }
}
