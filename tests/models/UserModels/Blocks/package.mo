within UserModels;
package Blocks "Small block library the user models are wired from"
end Blocks;
