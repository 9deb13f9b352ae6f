/*
 * formats.h - the documented header of a sweep file (docs/OUTPUTS.md), spelt
 * out for the tests: the writer and the reader make theirs from the
 * result-column table (src/io/result_columns.c), and the tests hold that table
 * to this text, which files already written rely on.
 */
#ifndef CAVSIM_TEST_FORMATS_H
#define CAVSIM_TEST_FORMATS_H

#define SWEEP_HEADER_DOC                                                                           \
    "plant,G_km,p_p,p_a,run,seed,case,tts_veh_h,tts_min_veh_h,delay_ratio,tts_free_veh_h,"         \
    "removable_ratio,messages,rmse,veh_in,veh_out,queue_end_veh,fuel_kg,co2_kg,fuel_ratio,"        \
    "co2_ratio,wall_s"

#define SWEEP_CHANNEL_COLUMNS_DOC "noise,p_loss,latency_steps,observer"

#endif
