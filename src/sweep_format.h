/*
 * sweep_format.h - the columns of a sweep file, current and older, as the
 * writer (sweep_job.c), the reader (sweep_rows.c) and the file checks
 * (sweep_file.c) all spell them.  Header only: the bottom of the sweep's
 * files, so that none of them needs the sweep runner for its column names.
 */
#ifndef CAVSIM_SWEEP_FORMAT_H
#define CAVSIM_SWEEP_FORMAT_H

/* The columns of a sweep file, in order. */
#define SWEEP_HEADER                                                                               \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,"         \
    "removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,"        \
    "co2_ratio,wall_s"

/* The columns a grid with any channel list (sweep.noise, sweep.p_loss,
 * sweep.latency_steps, sweep.observer) appends to SWEEP_HEADER: the values
 * each row ran with. */
#define SWEEP_CHANNEL_COLUMNS "noise,p_loss,latency_steps,observer"

/* The header of sweep files before tts_free_veh_h and removable_ratio. */
#define SWEEP_HEADER_V1                                                                            \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,messages,rmse,"          \
    "veh_in,veh_out,queue_end_veh,wall_s"

/* The header of sweep files before fuel_kg, co2_kg, fuel_ratio, co2_ratio. */
#define SWEEP_HEADER_V2                                                                            \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,"         \
    "removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,wall_s"

#endif
